"""The zero-label path, end to end, on a tiny rig: calibrate with OpenCV, write the rig folder,
`pvhdet synth rig=<folder>`, `pvhdet fit experiment=own_rig`, `pvhdet video` on distorted frames
with an empty-scene plate per camera (README "Your own cameras, no labels")."""

from __future__ import annotations

import json
from dataclasses import replace

import cv2
import numpy as np
import yaml

from pvhdet.data.undistort import undistort_pixels
from pvhdet.geometry import Camera
from pvhdet.simulator import FrameRenderer, build_scene, ground_texel, load_rig
from tests.helpers import run_cli as run

CAL = (96, 160)  # (H, W) of the calibration images
DIST = np.array([-0.18, 0.04, 0.0, 0.0, 0.0])
SYNTH = ["frames=8", "image_scale=0.5", "num_people=3", "workers=1"]
TINY = [
    "data.input_size=[48,80]",
    "grid.cell=0.4",
    "data.num_workers=0",
    "data.synth.frames=8",
    "data.synth.image_scale=0.5",
    "data.synth.num_people=3",
    "data.synth.workers=1",
    "data.synth.progress=false",
    "encoder.out_channels=16",
    "decoder.out_channels=16",
    "model.bev_channels=16",
    "grid.nz=2",
    "trainer.max_epochs=1",
    "trainer.enable_progress_bar=false",
    "callbacks.progress=null",
    "callbacks.figures=null",
    "logger=csv",
]


def true_cameras() -> list[Camera]:
    """The rig as it stands (what a calibration should find): 2 cameras over a 6 x 4 m area."""
    return [
        replace(Camera.look_at("left", (-3.0, -3.0, 3.5), (3.0, 2.0, 0.0), focal=110.0, size=CAL), dist=DIST),
        replace(Camera.look_at("right", (9.0, -3.0, 4.0), (3.0, 2.0, 0.0), focal=120.0, size=CAL), dist=DIST),
    ]


def calibrate(rig, cam: Camera) -> None:
    """What a user does: K and distortion from their intrinsic calibration, the pose from ground
    markers at known positions with cv2.solvePnP, written as OpenCV FileStorage XML."""
    markers = np.array([[x, y, 0.0] for x in (0.0, 2.0, 4.0, 6.0) for y in (0.0, 2.0, 4.0)])
    seen, _ = cv2.projectPoints(markers, cv2.Rodrigues(cam.R)[0], cam.t, cam.K, cam.dist)  # the clicked pixels
    ok, rvec, tvec = cv2.solvePnP(markers, seen, cam.K, cam.dist)
    assert ok
    for kind, folder, nodes in (
        ("intr", "intrinsic", {"camera_matrix": cam.K, "distortion_coefficients": cam.dist.reshape(-1, 1)}),
        ("extr", "extrinsic", {"rvec": rvec, "tvec": tvec}),
    ):
        (rig / "calibrations" / folder).mkdir(parents=True, exist_ok=True)
        fs = cv2.FileStorage(str(rig / "calibrations" / folder / f"{kind}_{cam.name}.xml"), cv2.FILE_STORAGE_WRITE)
        for key, value in nodes.items():
            fs.write(key, value)
        fs.release()


def distort(image: np.ndarray, cam: Camera) -> np.ndarray:
    """What the real camera would record: the pinhole image through the lens' distortion."""
    H, W = image.shape[:2]
    small = cam.resized(H, W)
    u, v = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    src = undistort_pixels(small, np.stack([u.ravel(), v.ravel()], 1)).reshape(H, W, 2).astype(np.float32)
    return cv2.remap(image, src[..., 0], src[..., 1], cv2.INTER_LINEAR)


def test_zero_label_path_end_to_end(tmp_path):
    rig = tmp_path / "myrig"
    cams = true_cameras()
    for cam in cams:
        calibrate(rig, cam)
    spec = {
        "name": "myrig",
        "unit": "m",
        "depth_sign": 1,
        "calibration_size": list(CAL),
        "grid": {"origin": [0.0, 0.0], "cell": 0.05, "shape": [120, 80]},
        "cameras": [{"name": "left", "images": "C1"}, {"name": "right", "images": "C2"}],
        "frame_rate": 5,
    }
    (rig / "dataset.yaml").write_text(yaml.safe_dump(spec))
    synth = tmp_path / "myrig_synth"
    run(["synth", f"rig={rig}", f"out={synth}", *SYNTH])
    run(["fit", "experiment=own_rig", f"rig={rig}", f"data.root={synth}", f"paths.data_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'fit'}", *TINY])
    ckpt = tmp_path / "fit" / "checkpoints" / "last.ckpt"
    assert ckpt.is_file()
    videos = tmp_path / "cameras"  # the rig's own (distorted) recordings, one image folder per camera
    for v, cam in enumerate(cams):
        (videos / f"C{v + 1}").mkdir(parents=True)
        for f in range(8):
            image = cv2.imread(str(synth / "Image_subsets" / f"C{v + 1}" / f"{f:08d}.png"))
            cv2.imwrite(str(videos / f"C{v + 1}" / f"{f:08d}.png"), distort(image, cam))
    plates = tmp_path / "plates"  # a photo of the empty scene per camera (here: the synthetic scene without people)
    plates.mkdir()
    scene = build_scene(load_rig(str(rig)), 8, 0, 3, ground_texel(0.5))
    for v, (cam, static) in enumerate(zip(cams, FrameRenderer(scene, (48, 80)).statics)):
        cv2.imwrite(str(plates / f"C{v + 1}.png"), distort(static.image, cam))
    out = tmp_path / "video"
    args = [f"ckpt_path={ckpt}", f"rig={rig}", f"videos={videos}", f"background.plates={plates}", "progress=false", "views=false"]
    run(["video", *args, f"out={out}", f"hydra.run.dir={out}"])
    summary = json.loads((out / "video.json").read_text())
    assert summary["frames"] == 8 and summary["problems"] == []
    assert len(json.loads((out / "detections.json").read_text())) == 8
    assert (out / "tracks.csv").is_file() and (out / "bev.mp4").stat().st_size > 0
    (plates / "C2.png").unlink()  # a missing plate: one line naming the folder and the camera, before any frame
    proc = run(["video", *args, f"out={tmp_path / 'again'}", f"hydra.run.dir={tmp_path / 'again'}"], check=False)
    lines = [line for line in proc.stderr.splitlines() if line.strip() and "Seed set" not in line]
    assert proc.returncode == 2 and "no background plate for camera right" in lines[-1] and "Traceback" not in proc.stderr
    assert not (tmp_path / "again" / "video.json").exists()
