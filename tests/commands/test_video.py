"""`pvhdet video` and `pvhdet export`: a trained model on a rig's synchronized cameras (image
folders or per-camera mp4 files, streamed in lockstep) and exported for that rig."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import numpy as np
import pytest
import torch
from scipy.optimize import linear_sum_assignment

from pvhdet.data.dataset import MultiviewFrames, TargetSpec
from pvhdet.data.formats import load_index, resolve_layout
from pvhdet.lit.module import DetectorLitModule
from tests.helpers import LEARN
from tests.helpers import run_cli as run

CAMERAS = ("C1", "C2", "C3")  # the smoke ring's image folders


@pytest.fixture(scope="module")
def trained(learned, data_dir) -> tuple[Path, Path]:
    """The short training run's checkpoint and its 40-frame ring dataset (a calibrated rig with images)."""
    return learned / "trained" / "checkpoints" / "last.ckpt", data_dir / "learn_ring"


def write_mp4(frames: list[Path], path: Path, fps: float) -> None:
    first = cv2.imread(str(frames[0]))
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (first.shape[1], first.shape[0]))
    for f in frames:
        writer.write(cv2.imread(str(f)))
    writer.release()


def video(ckpt: Path, rig: Path, videos, out: Path, *extra: str) -> dict:
    run(["video", f"ckpt_path={ckpt}", f"rig={rig}", f"videos={videos}", f"hydra.run.dir={out}", "progress=false", *extra])
    return json.loads((out / "video.json").read_text())


def detections(out: Path) -> dict[int, np.ndarray]:
    return {
        r["frame"]: np.array([[d["x_m"], d["y_m"]] for d in r["detections"]]).reshape(-1, 2)
        for r in json.loads((out / "detections.json").read_text())
    }


def test_image_folders_with_stored_masks_give_predicts_detections(trained, data_dir, tmp_path):
    """The video path (rig loader, fixed-rig model, frames streamed by reader threads) on the
    dataset's own image folders and stored masks reproduces `pvhdet predict` on that dataset, and
    so does the loop without reader threads (``read_ahead=0``), exactly."""
    ckpt, rig = trained
    summary = video(ckpt, rig, rig / "Image_subsets", tmp_path / "video", "silhouettes=rendered", "views=false")
    video(ckpt, rig, rig / "Image_subsets", tmp_path / "in_loop", "silhouettes=rendered", "views=false", "read_ahead=0")
    assert (tmp_path / "video" / "detections.json").read_text() == (tmp_path / "in_loop" / "detections.json").read_text()
    assert {"decode", "undistort", "silhouettes", "waiting for frames", "model", "tracker"} <= set(summary["stage_seconds"])
    common = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={rig}", *LEARN]
    run(["predict", *common, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'predict'}"])
    got, want = detections(tmp_path / "video"), detections(tmp_path / "predict")
    assert sorted(got) == sorted(want) == list(range(40))
    assert sum(len(d) for d in want.values()) > 40  # the model finds people
    for frame in want:
        assert got[frame] == pytest.approx(want[frame], abs=1e-3)


def test_frame_statistics_give_predicts_detections_too(trained, data_dir, tmp_path):
    """``norm_stats=frame`` reaches the video path's fixed-rig model as it reaches `pvhdet predict`:
    the same detections on every frame, and not the running statistics' ones."""
    ckpt, rig = trained
    video(ckpt, rig, rig / "Image_subsets", tmp_path / "video", "silhouettes=rendered", "views=false", "norm_stats=frame")
    common = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={rig}", *LEARN, "norm_stats=frame"]
    run(["predict", *common, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'predict'}"])
    run(["predict", *common[:-1], f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'running'}"])
    got, want, running = (detections(tmp_path / d) for d in ("video", "predict", "running"))
    assert sorted(got) == sorted(want) == list(range(40))
    for frame in want:
        assert got[frame] == pytest.approx(want[frame], abs=1e-3)
    assert any(len(want[f]) != len(running[f]) or not np.allclose(want[f], running[f], atol=1e-3) for f in want)


def test_the_openvino_runtime_gives_the_eager_loops_detections(trained, tmp_path):
    """``runtime=openvino``: the model exported into the run folder at the start and run by
    OpenVINO gives the eager loop's detections on every frame, and says which runtime ran."""
    pytest.importorskip("openvino")
    ckpt, rig = trained
    args = ("silhouettes=rendered", "views=false", "bev_video=false", "max_frames=12")
    eager = video(ckpt, rig, rig / "Image_subsets", tmp_path / "eager", *args)
    exported = video(ckpt, rig, rig / "Image_subsets", tmp_path / "openvino", *args, "runtime=openvino")
    assert (eager["runtime"], exported["runtime"]) == ("eager", "openvino")
    assert (tmp_path / "openvino" / "model.xml").is_file()
    got, want = detections(tmp_path / "openvino"), detections(tmp_path / "eager")
    assert sorted(got) == sorted(want) == list(range(12))
    assert sum(len(d) for d in want.values()) > 12
    for frame in want:
        assert got[frame] == pytest.approx(want[frame], abs=1e-3)


def test_mp4_files_give_the_image_folders_detections_within_codec_tolerance(trained, tmp_path):
    """Per-camera mp4 files (lossy mp4v at 128 x 72 pixels) and the image folders they were made
    from give the same detections up to the codec's noise, silhouettes from the online subtractor;
    the outputs (tracks, BEV video) are written."""
    ckpt, rig = trained
    fps = 2.0  # the ring's frame rate
    (tmp_path / "mp4").mkdir()
    for cam in CAMERAS:
        write_mp4(sorted((rig / "Image_subsets" / cam).glob("*.png")), tmp_path / "mp4" / f"{cam}.mp4", fps)
    folders = video(ckpt, rig, rig / "Image_subsets", tmp_path / "folders", "views=false")
    videos = video(ckpt, rig, tmp_path / "mp4", tmp_path / "videos")
    assert folders["frames"] == videos["frames"] == 40 and not folders["problems"] and not videos["problems"]
    a, b = detections(tmp_path / "folders"), detections(tmp_path / "videos")
    assert sorted(a) == sorted(b)
    matched, errors, total = 0, [], 0
    for frame in a:
        total += max(len(a[frame]), len(b[frame]))
        if len(a[frame]) and len(b[frame]):
            dist = np.linalg.norm(a[frame][:, None] - b[frame][None], axis=2)
            rows, cols = linear_sum_assignment(dist)
            close = dist[rows, cols] < 0.5
            matched += int(close.sum())
            errors += list(dist[rows, cols][close])
    assert total > 40
    assert matched >= 0.75 * total, f"only {matched} of {total} detections agree within 0.5 m"
    assert np.mean(errors) < 0.2
    capture = cv2.VideoCapture(str(tmp_path / "videos" / "bev.mp4"))
    assert int(capture.get(cv2.CAP_PROP_FRAME_COUNT)) == 40
    ok, first = capture.read()
    assert ok and first.shape[1] > first.shape[0]  # the map with the camera views beside it
    assert (tmp_path / "videos" / "tracks.csv").read_text().startswith("frame,")
    assert (tmp_path / "videos" / "frames.txt").read_text().split() == [str(f) for f in range(40)]


def test_a_missing_frame_is_reported_not_shifted(trained, tmp_path):
    """An image folder without frame 7 in one camera: frame 7 is skipped for every camera and
    reported; an mp4 that lost a frame is reported as shorter, and the run stops where it ends."""
    ckpt, rig = trained
    folders = tmp_path / "folders"
    for cam in CAMERAS:
        shutil.copytree(rig / "Image_subsets" / cam, folders / cam)
    (folders / "C2" / "00000007.png").unlink()
    summary = video(ckpt, rig, folders, tmp_path / "out_folders", "bev_video=false")
    assert summary["frames"] == 39
    assert any("frame 7" in p and "C2" in p for p in summary["problems"])
    assert "7" not in (tmp_path / "out_folders" / "frames.txt").read_text().split()

    (tmp_path / "mp4").mkdir()
    for cam in CAMERAS:
        frames = sorted((rig / "Image_subsets" / cam).glob("*.png"))
        write_mp4([f for f in frames if not (cam == "C3" and f.stem == "00000010")], tmp_path / "mp4" / f"{cam}.mp4", 2.0)
    summary = video(ckpt, rig, tmp_path / "mp4", tmp_path / "out_mp4", "bev_video=false")
    assert summary["frames"] == 39
    assert any("C3.mp4 has 39 of 40 frames" in p for p in summary["problems"])
    assert any("C3.mp4" in p and "ended" in p for p in summary["problems"])


def test_rig_errors_are_clear(trained, tmp_path):
    ckpt, rig = trained
    proc = run(["video", f"ckpt_path={ckpt}", f"rig={rig}", f"videos=[{rig / 'Image_subsets' / 'C1'}]", f"hydra.run.dir={tmp_path}"], check=False)
    assert proc.returncode == 2 and "camera count mismatch: 1 videos for a rig of 3 cameras" in proc.stderr
    shutil.copytree(rig / "calibrations", tmp_path / "rig" / "calibrations")
    text = (rig / "dataset.yaml").read_text().replace("depth_sign: 1", "depth_sign: auto")
    (tmp_path / "rig" / "dataset.yaml").write_text(text)
    proc = run(["video", f"ckpt_path={ckpt}", f"rig={tmp_path / 'rig'}", f"videos={rig / 'Image_subsets'}", f"hydra.run.dir={tmp_path}"], check=False)
    assert proc.returncode == 2 and "dataset.yaml" in proc.stderr and "depth_sign" in proc.stderr
    proc = run(
        ["video", f"ckpt_path={ckpt}", f"rig={rig}", f"videos={rig / 'Image_subsets'}", "runtime=tensorrt", f"hydra.run.dir={tmp_path}"], check=False
    )
    assert proc.returncode == 2 and "runtime must be one of" in proc.stderr and "'tensorrt'" in proc.stderr
    proc = run(["export", f"ckpt_path={ckpt}", "format=openvino", f"out={tmp_path / 'model.onnx'}", f"hydra.run.dir={tmp_path}"], check=False)
    assert proc.returncode == 2 and "must end in .xml for format=openvino" in proc.stderr


@pytest.mark.parametrize("fmt", ["onnx", "openvino", "torch"])
def test_export_matches_the_eager_checkpoint_on_a_real_sample(trained, tmp_path, fmt):
    """The exported file, run by its own runtime (onnxruntime, OpenVINO, torch.export.load), gives
    the eager checkpoint's heatmap on a frame of the rig as the dataset serves it (plan built from
    the sample's cameras)."""
    if fmt == "onnx":
        ort = pytest.importorskip("onnxruntime")
    if fmt == "openvino":
        ov = pytest.importorskip("openvino")
    ckpt, rig = trained
    run(["export", f"ckpt_path={ckpt}", f"format={fmt}", f"rig={rig}", f"hydra.run.dir={tmp_path}"])
    spec = json.loads(next(tmp_path.glob("*.json")).read_text())
    module = DetectorLitModule.load_from_checkpoint(ckpt, map_location="cpu").eval()
    index = load_index(rig, resolve_layout(rig, "auto"))
    sample = MultiviewFrames(index, [5], tuple(module.hparams.data["input_size"]), TargetSpec(module.bev_grid), silhouette_source="rendered")[0]
    with torch.no_grad():
        eager = module.net({k: v[None] for k, v in sample.items()})["center"].numpy()
    images, silhouettes = sample["images"].numpy(), sample["silhouettes"].numpy()
    assert spec["inputs"] == {"images": list(images.shape), "silhouettes": list(silhouettes.shape)}
    if fmt == "onnx":
        session = ort.InferenceSession(str(tmp_path / spec["model"]), providers=["CPUExecutionProvider"])
        center = session.run(["center"], {"images": images, "silhouettes": silhouettes})[0]
    elif fmt == "openvino":
        assert (tmp_path / spec["model"]).with_suffix(".bin").is_file() and not list(tmp_path.glob("*.onnx"))  # IR only, no leftover ONNX
        core = ov.Core()
        model = core.read_model(str(tmp_path / spec["model"]))
        ops = {op.get_type_name() for op in model.get_ops()}
        assert "EmbeddingBagOffsets" in ops and "GatherND" not in ops  # the bilinear sampling stays one fused op
        compiled = core.compile_model(model, "CPU", {"INFERENCE_PRECISION_HINT": "f32"})
        center = compiled({"images": images, "silhouettes": silhouettes})[compiled.output("center")]
    else:
        with torch.no_grad():
            center = torch.export.load(str(tmp_path / spec["model"])).module()(sample["images"], sample["silhouettes"])[0].numpy()
    assert np.abs(center - eager).max() < 1e-3
    assert np.abs(eager).max() > 1.0  # a real heatmap, not zeros
