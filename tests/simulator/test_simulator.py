"""The synthetic dataset generator: the public layout on disk, geometry of boxes and masks
checked against independent projections, determinism, resume and refusal to overwrite."""

from __future__ import annotations

import csv
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import cv2
import numpy as np
import pytest

from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, DatasetIndex, Layout, load_index, resolve_layout
from pvhdet.errors import DatasetError
from pvhdet.resources import resource_path
from pvhdet.simulator import build_scene, load_rig, synthesize
from pvhdet.simulator.people import Obstacle, simulate_walkers

SCALE = 0.1
RING = dict(frames=3, image_scale=SCALE, num_people=6, ring_cameras=3, workers=1, progress=False)


@pytest.fixture(scope="module")
def ring_root(tmp_path_factory) -> Path:
    return synthesize("ring", tmp_path_factory.mktemp("ring") / "ds", **RING)


@pytest.fixture(scope="module")
def wildtrack_root(tmp_path_factory) -> Path:
    return synthesize("wildtrack", tmp_path_factory.mktemp("wild") / "ds", frames=2, image_scale=SCALE, workers=1, progress=False)


@pytest.fixture(scope="module")
def multiviewx_root(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("mvx") / "ds"
    return synthesize("multiviewx", out, frames=2, image_scale=SCALE, num_people=12, workers=1, progress=False)


@pytest.fixture(scope="module")
def ring_dr_root(tmp_path_factory) -> Path:
    """The ring rig with every domain randomization component on (people who stand and sit included)."""
    return synthesize("ring", tmp_path_factory.mktemp("ring_dr") / "ds", randomize="full", **{**RING, "num_people": 12})


@pytest.fixture(scope="module")
def multiviewx_dr_root(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("mvx_dr") / "ds"
    return synthesize("multiviewx", out, frames=2, image_scale=SCALE, num_people=20, workers=1, progress=False, randomize="full")


def _tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _calibration(root: Path, layout: Layout, view: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """K, rvec, tvec (file units) read straight from the XML files (not through pvhdet)."""
    name = layout.camera_names[view]
    fs = cv2.FileStorage(str(root / "calibrations" / layout.intrinsic_dir / f"intr_{name}.xml"), cv2.FILE_STORAGE_READ)
    K = fs.getNode("camera_matrix").mat()
    fs.release()
    extr = root / "calibrations" / "extrinsic" / f"extr_{name}.xml"
    if layout.extrinsic_format == "text":
        xml = ET.parse(extr).getroot()
        rvec, tvec = (np.array(xml.find(k).text.split(), float) for k in ("rvec", "tvec"))
    else:
        fs = cv2.FileStorage(str(extr), cv2.FILE_STORAGE_READ)
        rvec, tvec = fs.getNode("rvec").mat().reshape(3), fs.getNode("tvec").mat().reshape(3)
        fs.release()
    return K, rvec, tvec


def _feet(root: Path, layout: Layout, view: int, xy: np.ndarray) -> np.ndarray:
    """Ground positions (N x 2 metres) projected with cv2.projectPoints -> N x 2 calibration pixels."""
    K, rvec, tvec = _calibration(root, layout, view)
    world = np.column_stack([xy, np.zeros(len(xy))]) / layout.metres_per_unit
    return cv2.projectPoints(world.reshape(-1, 1, 3), rvec, tvec, K, None)[0].reshape(-1, 2)


def _mask(index: DatasetIndex, view: int, frame: int) -> np.ndarray:
    L = index.layout
    path = index.root / "silhouettes" / "rendered" / L.image_dirs[view] / Path(L.image_name(frame)).with_suffix(".png").name
    mask = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert mask is not None, f"missing silhouette {path}"
    return mask


def _to_image(uv: np.ndarray, index: DatasetIndex) -> np.ndarray:
    """Calibration pixels -> stored-image pixels (pixel centres at integers)."""
    (H, W), (h, w) = index.layout.calibration_size, index.image_size
    return (np.asarray(uv) + 0.5) * np.array([w / W, h / H]) - 0.5


def test_ring_reads_back_with_its_generic_layout(ring_root):
    index = load_index(ring_root, resolve_layout(ring_root, "generic"), check_all_images=True)
    assert index.problems == []
    assert index.frames == [0, 1, 2]
    assert index.layout.num_views == 3 and index.layout.unit == "m" and index.layout.depth_sign == 1
    assert index.image_size == (72, 128) and index.layout.calibration_size == (720, 1280)
    for f in index.frames:
        ann = index.annotation(f)
        assert sorted(ann.person_id.tolist()) == list(range(6))
        assert np.isfinite(ann.boxes[..., 0]).any()


def test_wildtrack_is_read_by_the_public_layout_and_keeps_the_real_people(wildtrack_root):
    for layout in (WILDTRACK, resolve_layout(wildtrack_root, "generic")):
        index = load_index(wildtrack_root, layout)
        assert index.frames == [0, 5] and index.problems == [] and index.image_size == (108, 192)
    packaged = resource_path("wildtrack", "calibrations")
    for src in packaged.rglob("*.xml"):
        assert (wildtrack_root / "calibrations" / src.relative_to(packaged)).read_bytes() == src.read_bytes()
    with open(packaged.parent / "positions.csv") as fh:
        real = [(int(r["frame"]), int(r["personID"]), int(r["positionID"])) for r in csv.DictReader(fh)]
    for f in (0, 5):
        ann = index.annotation(f)
        assert sorted(zip(ann.person_id.tolist(), ann.position_id.tolist())) == sorted((p, q) for g, p, q in real if g == f)


def test_wildtrack_with_num_people_renders_simulated_walkers_on_its_grid(tmp_path):
    """num_people on the wildtrack rig swaps the real annotated people for that many simulated
    walkers inside its area, on its positionID grid, with no 400-frame cap (scene only: no pixels)."""
    rig = load_rig("wildtrack")
    scene = build_scene(rig, 401, seed=3, num_people=7)
    assert len(scene.people) == 401
    x0, x1, y0, y1 = rig.area
    for frame in scene.people:
        assert sorted(frame.person_id.tolist()) == list(range(7))
        assert ((frame.xy[:, 0] >= x0) & (frame.xy[:, 0] <= x1) & (frame.xy[:, 1] >= y0) & (frame.xy[:, 1] <= y1)).all()
        ids = WILDTRACK.grid.position_id_from_world(frame.xy)
        assert np.allclose(WILDTRACK.grid.world_from_position_id(ids), frame.xy, atol=1e-6)  # snapped to the grid
    root = synthesize("wildtrack", tmp_path / "ds", frames=2, image_scale=SCALE, num_people=6, workers=1, progress=False)
    index = load_index(root, WILDTRACK)
    assert index.problems == [] and [len(index.annotation(f).person_id) for f in index.frames] == [6, 6]


@pytest.mark.parametrize("name", ["ring", "wildtrack", "multiviewx", "ring_dr", "multiviewx_dr"])
def test_box_bottoms_sit_on_the_projected_ground_positions(name, request):
    root = request.getfixturevalue(f"{name}_root")
    index = load_index(root, resolve_layout(root, "generic"))
    dy, dist, inside = [], [], []
    for f in index.frames:
        ann = index.annotation(f)
        for v in range(index.num_views):
            box = ann.boxes[:, v]
            seen = np.isfinite(box[:, 0])
            foot = _feet(root, index.layout, v, ann.xy[seen])
            box = box[seen]
            dy += list(np.abs(box[:, 3] - foot[:, 1]))
            dist += list(np.hypot((box[:, 0] + box[:, 2]) / 2 - foot[:, 0], box[:, 3] - foot[:, 1]))
            inside += list((box[:, 0] <= foot[:, 0]) & (foot[:, 0] <= box[:, 2]) & (box[:, 1] < foot[:, 1]))
    assert len(dy) > 20
    assert np.median(dy) < 4.0  # ymax is the sole of the lower foot, full-resolution pixels
    assert np.median(dist) < 10.0  # bottom centre; the rest is the perspective lean of the body
    assert np.mean(inside) > 0.98


@pytest.mark.parametrize("name", ["ring", "wildtrack", "ring_dr", "multiviewx_dr"])
def test_silhouettes_cover_the_visible_feet_and_stay_inside_the_boxes(name, request):
    root = request.getfixturevalue(f"{name}_root")
    index = load_index(root, resolve_layout(root, "generic"))
    H, W = index.image_size
    hits, covered, total = [], 0, 0
    for f in index.frames:
        ann = index.annotation(f)
        for v in range(index.num_views):
            mask = _mask(index, v, f)
            assert mask.shape == (H, W) and mask.dtype == np.uint8
            assert set(np.unique(mask).tolist()) <= {0, 255}
            seen = np.isfinite(ann.boxes[:, v, 0])
            boxes = ann.boxes[seen, v]
            union = np.zeros((H, W), bool)
            for x0, y0, x1, y1 in _to_image(boxes.reshape(-1, 2), index).reshape(-1, 4):
                union[max(math.floor(y0) - 1, 0) : math.ceil(y1) + 2, max(math.floor(x0) - 1, 0) : math.ceil(x1) + 2] = True
            covered += int((mask[union] > 0).sum())
            total += int((mask > 0).sum())
            feet = _to_image(_feet(root, index.layout, v, ann.xy[seen]), index)
            size = (boxes[:, 2:] - boxes[:, :2]) * np.array([W, H]) / np.array(index.layout.calibration_size[::-1])
            for (u, y), (bw, bh) in zip(feet, size):
                if 0 <= u <= W - 1 and 0 <= y <= H - 1:
                    rows = slice(max(math.floor(y - 0.12 * bh) - 1, 0), math.ceil(y) + 1)
                    win = mask[rows, max(math.floor(u - bw / 4), 0) : math.ceil(u + bw / 4) + 1]
                    hits.append(win.size > 0 and win.max() == 255)
    assert total > 0 and covered / total > 0.99  # every visible person pixel lies in a visible box
    assert len(hits) > 10 and np.mean(hits) > 0.8


def test_multiviewx_keeps_its_negative_depth_sign(multiviewx_root):
    index = load_index(multiviewx_root, MULTIVIEWX)
    assert resolve_layout(multiviewx_root, "generic").depth_sign == -1
    assert index.image_size == (108, 192)
    z = []
    for f in index.frames:
        ann = index.annotation(f)
        for v in range(index.num_views):
            _, rvec, tvec = _calibration(multiviewx_root, MULTIVIEWX, v)
            R = cv2.Rodrigues(rvec)[0]
            seen = np.isfinite(ann.boxes[:, v, 0])
            z += list((np.column_stack([ann.xy[seen], np.full(seen.sum(), 1.0)]) @ R.T + tvec)[:, 2])
    assert len(z) > 10 and max(z) < 0


def test_same_parameters_give_the_same_bytes_with_any_worker_count(ring_root, tmp_path):
    again = synthesize("ring", tmp_path / "pooled", **{**RING, "workers": 2})
    assert _tree(again) == _tree(ring_root)


def test_resume_redraws_only_the_missing_frame(tmp_path):
    root = synthesize("ring", tmp_path / "ds", **RING)
    before = _tree(root)
    layout = resolve_layout(root, "generic")
    (root / "annotations_positions" / layout.annotation_name(1)).unlink()
    (root / "Image_subsets" / "C2" / layout.image_name(1)).unlink()
    kept = root / "Image_subsets" / "C2" / layout.image_name(2)
    stamp = kept.stat().st_mtime_ns
    synthesize("ring", root, **RING)
    assert _tree(root) == before
    assert kept.stat().st_mtime_ns == stamp  # the complete frame was skipped, not redrawn


def test_refuses_other_parameters_and_foreign_folders(tmp_path):
    root = synthesize("ring", tmp_path / "ds", **{**RING, "frames": 1})
    with pytest.raises(DatasetError, match="different parameters"):
        synthesize("ring", root, **{**RING, "frames": 1, "seed": 1})
    synthesize("ring", root, **{**RING, "frames": 1, "seed": 1}, overwrite=True)
    assert '"seed": 1' in (root / "synth.json").read_text()
    foreign = tmp_path / "real"
    (foreign / "annotations_positions").mkdir(parents=True)
    (foreign / "annotations_positions" / "00000000.json").write_text("[]")
    with pytest.raises(DatasetError, match="not a pvhdet synthetic dataset"):
        synthesize("ring", foreign, **{**RING, "frames": 1})
    assert (foreign / "annotations_positions" / "00000000.json").read_text() == "[]"


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(rig="nope"),
        dict(rig="ring", frames=0),
        dict(rig="ring", image_scale=0.0),
        dict(rig="ring", image_scale=1.5),
        dict(rig="wildtrack", frames=401),
        dict(rig="wildtrack", num_people=0),
        dict(rig="ring", ring_cameras=0),
        dict(rig="ring", workers=0),
    ],
)
def test_bad_arguments_raise_before_writing(kwargs, tmp_path):
    with pytest.raises(ValueError):
        synthesize(out=tmp_path / "ds", progress=False, **kwargs)
    assert not (tmp_path / "ds").exists()


def test_walkers_move_smoothly_without_collisions_inside_the_area():
    area = (0.0, 25.0, 0.0, 16.0)
    obstacles = [Obstacle((12.0, 8.0), 1.0), Obstacle((5.0, 4.0), 0.5)]
    frames = simulate_walkers(area, obstacles, 40, 60, seed=3)
    xy = np.stack([f.xy for f in frames])  # T x P x 2
    gaps = np.linalg.norm(xy[:, :, None] - xy[:, None], axis=-1) + np.eye(40) * 1e3
    assert gaps.min() > 0.5
    assert (xy[..., 0] >= 0).all() and (xy[..., 0] <= 25).all() and (xy[..., 1] >= 0).all() and (xy[..., 1] <= 16).all()
    for o in obstacles:
        assert np.linalg.norm(xy - np.array(o.xy), axis=-1).min() > o.radius
    step = np.linalg.norm(np.diff(xy, axis=0), axis=-1)  # metres per 0.5 s frame
    assert step.max() < 1.5 * 1.3 * 0.5 + 1e-6 and np.median(step) > 0.2
    moving = step[1:] > 0.2
    heading = np.arctan2(*np.diff(xy, axis=0)[1:].transpose(2, 0, 1)[::-1])
    yaw = np.stack([f.yaw for f in frames])[2:]
    assert np.median(np.abs(np.angle(np.exp(1j * (heading - yaw))))[moving]) < 0.5
