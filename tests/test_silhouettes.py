"""Silhouette sources, storage, the resumable driver and the load-time error model.

The test datasets are built here: two look-at cameras over a 10 m x 10 m area, a static
textured background per camera, and people drawn as coloured ellipses inscribed in their
projected boxes (which gives exact ground-truth masks). Calibration is 240 x 320, images are
stored at half that size, so every source has to scale the annotation boxes.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch

from pvhdet.data.formats import FrameAnnotation, Layout, load_index, write_annotation, write_camera
from pvhdet.errors import DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.data.boxes import fill_boxes, scale_boxes
from pvhdet.data.mask_errors import MaskErrorModel
from pvhdet.data.masks import read_mask, silhouette_path, write_mask_atomic
from pvhdet.silhouettes import compute_silhouettes, maskrcnn
from pvhdet.silhouettes.background import clean_foreground

CAL_SIZE = (240, 320)  # (H, W) the calibrations describe
IMG_SIZE = (120, 160)  # (H, W) the images are stored at
PERSON_HEIGHT = 1.8
LAYOUT = Layout(
    name="toy",
    camera_names=("CamA", "CamB"),
    image_dirs=("C1", "C2"),
    grid=WorldGrid(origin=(0.0, 0.0), cell=0.05, nx=200, ny=200),
    calibration_size=CAL_SIZE,
    unit="m",
    depth_sign=1,
    annotation_digits=8,
    image_digits=8,
    image_ext=".png",
)
# Small, fast Mask R-CNN for CPU tests (torchvision MaskRCNN keyword arguments).
SMALL_MASKRCNN = dict(min_size=96, max_size=128, rpn_post_nms_top_n_test=20, box_detections_per_img=4, box_score_thresh=0.0)


def toy_cameras():
    return [
        Camera.look_at("CamA", (5.0, -4.0, 5.0), (5.0, 5.0, 0.0), focal=260.0, size=CAL_SIZE),
        Camera.look_at("CamB", (-4.0, 5.0, 5.0), (5.0, 5.0, 0.0), focal=260.0, size=CAL_SIZE),
    ]


def person_box(camera, xy) -> np.ndarray:
    """Calibration-pixel box (xmin, ymin, xmax, ymax) of a 1.8 m person standing at ``xy``."""
    uv, _ = camera.project(np.array([[xy[0], xy[1], 0.0], [xy[0], xy[1], PERSON_HEIGHT]]))
    (u, v_foot), (_, v_head) = uv
    half_w = 0.2 * (v_foot - v_head)
    return np.array([u - half_w, v_head, u + half_w, v_foot])


def to_stored(p: np.ndarray) -> np.ndarray:
    """Calibration pixel coordinates -> stored-image pixel coordinates, u -> (u + 0.5) s - 0.5."""
    return (p + 0.5) * (IMG_SIZE[0] / CAL_SIZE[0]) - 0.5


def build_dataset(root: Path, frames: int, people: int, seed: int = 0, images: bool = True) -> dict:
    """Write a toy dataset at ``root``; returns ground-truth masks {(view, frame): bool H x W}."""
    rng = np.random.default_rng(seed)
    cams = toy_cameras()
    for cam in cams:
        write_camera(root, LAYOUT, cam)
    LAYOUT.to_yaml(root / "dataset.yaml")
    (root / "annotations_positions").mkdir(parents=True)
    backgrounds = []
    for _ in cams:  # smooth blobs plus fine texture, 40..210
        coarse = cv2.resize(rng.uniform(40, 210, (6, 8, 3)).astype(np.float32), IMG_SIZE[::-1], interpolation=cv2.INTER_CUBIC)
        backgrounds.append(np.clip(coarse + rng.normal(0, 12, (*IMG_SIZE, 3)), 0, 255).astype(np.float32))
    hues = rng.integers(0, 180, people)
    colours = [tuple(int(c) for c in cv2.cvtColor(np.uint8([[[h, 230, 230]]]), cv2.COLOR_HSV2BGR)[0, 0]) for h in hues]
    pos = rng.uniform(2.5, 7.5, (people, 2))
    vel = rng.normal(0, 1, (people, 2))
    vel *= 0.3 / np.linalg.norm(vel, axis=1, keepdims=True)
    gt = {}
    for f in range(frames):
        pos += vel
        vel[(pos < 2.0) | (pos > 8.0)] *= -1
        pid = LAYOUT.grid.position_id_from_world(pos)
        xy = LAYOUT.grid.world_from_position_id(pid)
        boxes = np.stack([[person_box(cam, p) for cam in cams] for p in xy])  # N x V x 4
        ann = FrameAnnotation(frame=f, person_id=np.arange(people), position_id=pid, xy=xy, boxes=boxes)
        write_annotation(root / "annotations_positions" / LAYOUT.annotation_name(f), ann)
        for v, cam in enumerate(cams):
            image = backgrounds[v] + rng.normal(0, 2.0, (*IMG_SIZE, 3))
            mask = np.zeros(IMG_SIZE, np.uint8)
            shade = np.zeros(IMG_SIZE, np.uint8)
            for x0, _, x1, y1 in to_stored(boxes[:, v]):  # cast shadows on the ground, not people
                w = x1 - x0
                cv2.ellipse(shade, (int(round(x1 + 0.5 * w)), int(round(y1))), (int(round(w)), int(round(max(3, 0.4 * w)))), 0, 0, 360, 255, -1)
            image[shade > 0] *= 0.6
            depth = [cam.project(np.array([[*p, 0.0]]))[1][0] for p in xy]
            for n in np.argsort(depth)[::-1]:  # far to near
                x0, y0, x1, y1 = to_stored(boxes[n, v])
                centre = (int(round((x0 + x1) / 2)), int(round((y0 + y1) / 2)))
                axes = (int(round((x1 - x0) / 2)), int(round((y1 - y0) / 2)))
                cv2.ellipse(image, centre, axes, 0, 0, 360, colours[n], -1)
                cv2.ellipse(mask, centre, axes, 0, 0, 360, 255, -1)
            gt[(v, f)] = mask > 0
            if images:
                folder = root / "Image_subsets" / LAYOUT.image_dirs[v]
                folder.mkdir(parents=True, exist_ok=True)
                cv2.imwrite(str(folder / LAYOUT.image_name(f)), np.clip(image, 0, 255).astype(np.uint8))
    return gt


def png_files(root: Path, source: str) -> list[Path]:
    return sorted((root / "silhouettes" / source).rglob("*.png"))


@pytest.fixture
def one_thread():
    """Single-threaded torch: on the shared 2-core machine, 2 threads are up to 10x slower under load."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.fixture(scope="module")
def weights_file(tmp_path_factory) -> Path:
    """Randomly initialised maskrcnn_resnet50_fpn_v2 weights whose classifier prefers 'person'."""
    torch.manual_seed(0)
    model = maskrcnn.maskrcnn_resnet50_fpn_v2(weights=None, weights_backbone=None, num_classes=maskrcnn.COCO_NUM_CLASSES)
    with torch.no_grad():
        model.roi_heads.box_predictor.cls_score.bias[maskrcnn.PERSON_LABEL] += 20.0
    path = tmp_path_factory.mktemp("weights") / "random_maskrcnn.pth"
    torch.save(model.state_dict(), path)
    return path


# --------------------------------------------------------------------------------------------
# Paths and files


def test_silhouette_path_uses_image_folder_and_png_name(tmp_path):
    layout = Layout(
        name="x", camera_names=("a", "b"), image_dirs=("C1", "Cam2"), grid=LAYOUT.grid, calibration_size=CAL_SIZE,
        image_digits=4, image_ext=".jpg",
    )
    assert silhouette_path(tmp_path, layout, "boxes", 1, 7) == tmp_path / "silhouettes" / "boxes" / "Cam2" / "0007.png"
    with pytest.raises(ValueError, match="view 2"):
        silhouette_path(tmp_path, layout, "boxes", 2, 7)


def test_write_then_read_mask_round_trip_and_errors(tmp_path):
    mask = np.random.default_rng(0).integers(0, 256, IMG_SIZE, dtype=np.uint8)
    path = tmp_path / "a" / "m.png"
    write_mask_atomic(path, mask)
    assert np.array_equal(read_mask(path, IMG_SIZE), mask.astype(np.float32) / 255)
    assert [p.name for p in path.parent.iterdir()] == ["m.png"]  # no temp file left
    with pytest.raises(DatasetError, match="m.png.*expected 161x120"):
        read_mask(path, (120, 161))
    truncated = tmp_path / "t.png"
    truncated.write_bytes(path.read_bytes()[:60])
    with pytest.raises(DatasetError, match="t.png.*not a readable"):
        read_mask(truncated, IMG_SIZE)
    cv2.imwrite(str(tmp_path / "rgb.png"), np.zeros((*IMG_SIZE, 3), np.uint8))
    with pytest.raises(DatasetError, match="rgb.png.*single-channel"):
        read_mask(tmp_path / "rgb.png", IMG_SIZE)
    with pytest.raises(ValueError, match="uint8"):
        write_mask_atomic(tmp_path / "f.png", mask.astype(np.float32))


def test_rendered_source_is_checked_not_computed(tmp_path):
    build_dataset(tmp_path, frames=2, people=2, images=False)
    index = load_index(tmp_path, LAYOUT)
    with pytest.raises(DatasetError, match="4 of 4 rendered masks are missing"):
        compute_silhouettes(index, "rendered", progress=False)
    for v in range(2):
        for f in index.frames:
            write_mask_atomic(silhouette_path(tmp_path, LAYOUT, "rendered", v, f), np.zeros(CAL_SIZE, np.uint8))
    assert compute_silhouettes(index, "rendered", progress=False) == 0
    with pytest.raises(ValueError, match="unknown silhouette source"):
        compute_silhouettes(index, "sam", progress=False)


# --------------------------------------------------------------------------------------------
# Boxes (oracle) and background subtraction


def test_box_masks_contain_every_visible_foot_point(tmp_path):
    build_dataset(tmp_path, frames=6, people=8, seed=1)
    index = load_index(tmp_path, LAYOUT)
    assert compute_silhouettes(index, "boxes", progress=False) == 2 * 6
    stored_cams = [cam.resized(*IMG_SIZE) for cam in index.cameras]
    s = IMG_SIZE[0] / CAL_SIZE[0]
    rows, cols = np.mgrid[0 : IMG_SIZE[0], 0 : IMG_SIZE[1]]
    checked = 0
    for f in index.frames:
        ann = index.annotation(f)
        for v, cam in enumerate(stored_cams):
            mask = read_mask(silhouette_path(tmp_path, LAYOUT, "boxes", v, f), IMG_SIZE)
            visible = ~np.isnan(ann.boxes[:, v]).any(axis=1)
            uv, depth = cam.project(np.concatenate([ann.xy, np.zeros((len(ann), 1))], axis=1))
            for n in np.flatnonzero(visible & (depth > 0)):
                c, r = np.rint(uv[n]).astype(int)
                if 0 <= r < IMG_SIZE[0] and 0 <= c < IMG_SIZE[1]:
                    assert mask[r, c] == 1.0, f"frame {f} view {v}: foot of person {n} at ({c}, {r}) outside the box mask"
                    checked += 1
            # Two-sided bound: 1 inside the boxes shrunk by a pixel, 0 beyond a pixel and a half.
            inside = np.zeros(IMG_SIZE, bool)
            near = np.zeros(IMG_SIZE, bool)
            for x0, y0, x1, y1 in ann.boxes[visible, v]:
                a, b, c_, d = (x0 - 0.5) * s - 0.5, (y0 - 0.5) * s - 0.5, (x1 + 0.5) * s - 0.5, (y1 + 0.5) * s - 0.5
                inside |= (cols >= a + 1) & (cols <= c_ - 1) & (rows >= b + 1) & (rows <= d - 1)
                near |= (cols >= a - 1.5) & (cols <= c_ + 1.5) & (rows >= b - 1.5) & (rows <= d + 1.5)
            assert (mask[inside] == 1).all() and (mask[~near] == 0).all()
    assert checked >= 60


def test_scale_boxes_keeps_covered_area():
    # A box covering pixels 10..19 x 4..7 at calibration size covers [9.5, 19.5] x [3.5, 7.5];
    # at half size that area is [4.5, 9.5] x [1.5, 3.5] in pixel-centre coordinates.
    extent = scale_boxes(np.array([[10.0, 4.0, 19.0, 7.0]]), (100, 200), (50, 100))
    assert np.allclose(extent, [[4.5, 1.5, 9.5, 3.5]])
    mask = fill_boxes(extent, (50, 100))
    assert np.array_equal(np.argwhere(mask.any(0)).ravel(), np.arange(5, 10))
    assert np.array_equal(np.argwhere(mask.any(1)).ravel(), np.arange(2, 4))
    assert np.isnan(scale_boxes(np.full((1, 4), np.nan), (100, 200), (50, 100))).all()


@pytest.mark.parametrize("method", ["mog2", "knn"])
def test_background_subtraction_iou_against_ground_truth(tmp_path, method):
    gt = build_dataset(tmp_path, frames=30, people=5, seed=2)
    index = load_index(tmp_path, LAYOUT)
    assert compute_silhouettes(index, "background", progress=False, method=method) == 2 * 30
    inter = union = 0
    per_frame = []
    for (v, f), truth in gt.items():
        pred = read_mask(silhouette_path(tmp_path, LAYOUT, "background", v, f), IMG_SIZE) > 0.5
        i, u = (pred & truth).sum(), (pred | truth).sum()
        inter, union = inter + i, union + u
        per_frame.append(i / max(u, 1))
    iou = inter / union
    first = np.round(per_frame[:3], 3).tolist()
    print(f"\nbackground ({method}) vs ground truth: pooled IoU {iou:.3f}, mean per-image {np.mean(per_frame):.3f}, first {first}")
    assert iou >= 0.6
    assert min(per_frame[:3]) >= 0.4  # the warm-up pass gives the first frames a model too
    assert compute_silhouettes(index, "background", progress=False) == 0  # everything exists: nothing to do


# --------------------------------------------------------------------------------------------
# Mask R-CNN


def test_clean_foreground_drops_shadows_specks_and_fills_holes():
    raw = np.zeros((40, 40), np.uint8)
    raw[5:30, 5:20] = 255  # a person ...
    raw[15:17, 11:13] = 0  # ... with a 2 x 2 hole
    raw[34, 34] = 255  # a one-pixel speck
    raw[20:35, 22:38] = 127  # a shadow
    out = clean_foreground(raw, open_px=3, close_px=5)
    expected = np.zeros_like(raw)
    expected[5:30, 5:20] = 255
    expected[[5, 5, 29, 29], [5, 19, 5, 19]] = 0  # opening by the 3 x 3 cross cuts the corners
    assert np.array_equal(out, expected)


def test_person_mask_union_keeps_only_confident_persons():
    g = torch.Generator().manual_seed(0)
    masks = torch.rand(5, 1, 6, 7, generator=g)
    det = {
        "labels": torch.tensor([1, 3, 1, 1, 18]),
        "scores": torch.tensor([0.9, 0.99, 0.3, 0.5, 0.95]),
        "masks": masks,
    }
    union = maskrcnn.person_mask_union(det, (6, 7), score_threshold=0.5)
    assert torch.equal(union, torch.maximum(masks[0, 0], masks[3, 0]))
    none = {"labels": torch.tensor([3]), "scores": torch.tensor([0.99]), "masks": masks[:1]}
    assert torch.equal(maskrcnn.person_mask_union(none, (6, 7)), torch.zeros(6, 7))


def test_coco_weights_offline_error_names_the_file(tmp_path, monkeypatch):
    monkeypatch.setenv("TORCH_HOME", str(tmp_path))
    monkeypatch.setenv("PVHDET_OFFLINE", "1")
    with pytest.raises(RuntimeError) as info:
        maskrcnn.build_model("coco")
    assert str(tmp_path / "hub" / "checkpoints" / "maskrcnn_resnet50_fpn_v2_coco-73cbd019.pth") in str(info.value)
    assert "weights=" in str(info.value)
    with pytest.raises(FileNotFoundError, match="nope.pth"):
        maskrcnn.build_model(tmp_path / "nope.pth")


def test_maskrcnn_round_trip_from_local_weights(tmp_path, weights_file, one_thread):
    build_dataset(tmp_path, frames=3, people=3, seed=3)
    index = load_index(tmp_path, LAYOUT)
    kwargs = dict(weights=weights_file, score_threshold=0.0, **SMALL_MASKRCNN)
    assert compute_silhouettes(index, "maskrcnn", batch_size=4, progress=False, **kwargs) == 2 * 3
    assert len(png_files(tmp_path, "maskrcnn")) == 2 * 3
    model = maskrcnn.build_model(weights_file, **SMALL_MASKRCNN)
    for v, f in [(0, 0), (1, 2)]:
        rgb = cv2.cvtColor(cv2.imread(str(index.image_paths[f][v])), cv2.COLOR_BGR2RGB)
        with torch.inference_mode():
            det = model([torch.from_numpy(rgb).permute(2, 0, 1).float() / 255])[0]
        expected = det["masks"][det["labels"] == 1, 0].amax(0).numpy()  # every person detection (threshold 0)
        stored = read_mask(silhouette_path(tmp_path, LAYOUT, "maskrcnn", v, f), IMG_SIZE)
        assert expected.shape == IMG_SIZE and expected.max() > 0.5
        assert np.abs(stored - expected).max() <= 1.0 / 255 + 1e-3


def test_interrupted_run_resumes_without_corrupt_files(tmp_path, weights_file, one_thread):
    frames = 8
    build_dataset(tmp_path, frames=frames, people=2, seed=4)
    script = textwrap.dedent(
        f"""
        from pvhdet.data.formats import load_index, resolve_layout
        from pvhdet.silhouettes import compute_silhouettes
        root = {str(tmp_path)!r}
        index = load_index(root, resolve_layout(root, "generic"))
        compute_silhouettes(index, "maskrcnn", batch_size=1, progress=False, weights={str(weights_file)!r},
                            score_threshold=0.0, **{SMALL_MASKRCNN!r})
        """
    )
    log = tmp_path / "child.log"
    with open(log, "wb") as err:
        env = dict(os.environ, OMP_NUM_THREADS="1")
        proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=err, env=env)
    deadline = time.monotonic() + 90
    try:
        while len(png_files(tmp_path, "maskrcnn")) < 4 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        proc.kill()  # SIGKILL
    finally:
        proc.wait()
    assert proc.returncode == -signal.SIGKILL, f"run ended before it could be killed: {log.read_text()[-2000:]}"
    before = {p: p.read_bytes() for p in png_files(tmp_path, "maskrcnn")}
    assert 4 <= len(before) < 2 * frames
    for p in before:
        read_mask(p, IMG_SIZE)  # every mask on disk is complete
    leftover = tmp_path / "silhouettes" / "maskrcnn" / "C1" / ".00000003.png.x1y2z3.tmp"
    leftover.write_bytes(b"half a png")

    index = load_index(tmp_path, LAYOUT)
    kwargs = dict(weights=weights_file, score_threshold=0.0, **SMALL_MASKRCNN)
    written = compute_silhouettes(index, "maskrcnn", batch_size=4, progress=False, **kwargs)
    after = png_files(tmp_path, "maskrcnn")
    assert written == 2 * frames - len(before)
    assert after == sorted(silhouette_path(tmp_path, LAYOUT, "maskrcnn", v, f) for v in range(2) for f in range(frames))
    assert all(p.read_bytes() == data for p, data in before.items())  # nothing overwritten
    assert all(read_mask(p, IMG_SIZE).shape == IMG_SIZE for p in after)
    assert not list((tmp_path / "silhouettes").rglob("*.tmp"))


# --------------------------------------------------------------------------------------------
# Error model


def grid_of_people(rng, n_rows=6, n_cols=10, size=(120, 200)):
    """A mask of non-overlapping filled boxes (value 1) and their extents; two rows not visible."""
    h, w = size[0] // n_rows, size[1] // n_cols
    corners = [(c * w, r * h) for r in range(n_rows) for c in range(n_cols)]
    boxes = np.array([[x + 2, y + 2, x + w - 3, y + h - 3] for x, y in corners], float)
    boxes += rng.uniform(-0.4, 0.4, boxes.shape)
    mask = fill_boxes(boxes, size).astype(np.float32) / 255
    boxes[:2] = np.nan
    return mask, boxes


def test_zero_strength_returns_input_exactly():
    rng = np.random.default_rng(0)
    mask, boxes = grid_of_people(rng)
    mask = np.clip(mask + rng.uniform(0, 0.3, mask.shape), 0, 1)  # float64: a float32 copy would differ
    for model in (MaskErrorModel(), MaskErrorModel.preset("none"), MaskErrorModel(fp_blob_size=0.3, seed=5)):
        out = model(mask, boxes, rng)
        assert out.dtype == mask.dtype and np.array_equal(out, mask)


def test_miss_prob_drops_that_share_of_people():
    p, dropped, total = 0.3, 0, 0
    model = MaskErrorModel(miss_prob=p, seed=1)
    rng = np.random.default_rng(1)
    for image in range(100):
        mask, boxes = grid_of_people(rng)
        out = model(mask, boxes, model.generator(image))
        for box in boxes[np.isfinite(boxes).all(1)]:
            region = out[fill_boxes(box[None], mask.shape) > 0]
            assert region.max() == region.min(), "a person is either dropped entirely or kept entirely"
            dropped += region.max() == 0
            total += 1
    share = dropped / total
    tolerance = 4 * np.sqrt(p * (1 - p) / total)
    print(f"\nmiss_prob {p}: dropped {dropped} of {total} people ({share:.3f})")
    assert abs(share - p) <= tolerance


def test_missed_person_keeps_pixels_of_overlapping_kept_person():
    size = (20, 30)
    a, b = np.array([2.0, 2.0, 14.0, 17.0]), np.array([10.0, 4.0, 25.0, 18.0])
    mask = (fill_boxes(np.stack([a, b]), size) > 0).astype(np.float32)
    in_a, in_b = fill_boxes(a[None], size) > 0, fill_boxes(b[None], size) > 0
    expected = {
        "none": mask,
        "a": mask * ~(in_a & ~in_b),
        "b": mask * ~(in_b & ~in_a),
        "both": np.zeros(size, np.float32),
    }
    model = MaskErrorModel(miss_prob=0.5)
    seen = set()
    for k in range(60):
        out = model(mask, np.stack([a, b, np.full(4, np.nan)]), model.generator(k))
        match = [name for name, e in expected.items() if np.array_equal(out, e)]
        assert len(match) == 1
        seen.add(match[0])
    assert seen == set(expected)


def test_dilation_and_erosion_use_a_disc_of_the_sampled_radius():
    point = np.zeros((15, 15), np.float32)
    point[7, 7] = 1.0
    out = MaskErrorModel(erode_dilate_px=3.0)(point, np.zeros((0, 4)))
    rr, cc = np.mgrid[0:15, 0:15]
    assert np.array_equal(out > 0, (rr - 7) ** 2 + (cc - 7) ** 2 <= 9)
    square = np.zeros((15, 15), np.float32)
    square[3:10, 4:11] = 1.0  # 7 x 7
    eroded = MaskErrorModel(erode_dilate_px=-1.0)(square, np.zeros((0, 4)))
    assert np.argwhere(eroded > 0).min(0).tolist() == [4, 5] and np.argwhere(eroded > 0).max(0).tolist() == [8, 9]


def test_false_positive_blobs_follow_the_rate():
    rate, n_images = 3.0, 200
    model = MaskErrorModel(false_positive_rate=rate, fp_blob_size=0.06)
    counts = []
    for k in range(n_images):
        out = model(np.zeros((200, 300), np.float32), np.zeros((0, 4)), model.generator(k))
        counts.append(cv2.connectedComponents((out > 0).astype(np.uint8))[0] - 1)
    assert abs(np.mean(counts) - rate) <= 4 * np.sqrt(rate / n_images) + 0.1  # + overlaps merging blobs


def test_blur_spreads_mass_and_validation():
    point = np.zeros((31, 31), np.float32)
    point[15, 15] = 1.0
    out = MaskErrorModel(blur_sigma=2.0)(point, np.zeros((0, 4)))
    assert abs(out.sum() - 1.0) < 1e-3 and out.max() < 0.1 and out[15, 15] == out.max()
    with pytest.raises(ValueError, match="miss_prob"):
        MaskErrorModel(miss_prob=1.5)
    with pytest.raises(ValueError, match="boxes"):
        MaskErrorModel(miss_prob=0.5)(point, np.zeros((3, 5)))
    with pytest.raises(ValueError, match="preset"):
        MaskErrorModel.preset("sam_like")
