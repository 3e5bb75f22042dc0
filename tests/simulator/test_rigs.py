"""Rendering any rig: a rig folder as ``pvhdet video`` reads it, and the seeded random rig sampler."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from pvhdet.data.formats import Layout, load_index, read_rig, write_camera
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.simulator import load_rig, synthesize
from pvhdet.simulator.rigs import RANDOM_DISTANCE, RANDOM_FOCAL, RANDOM_HEIGHT
from tests.helpers import run_cli

CAL = (96, 160)  # (H, W) of the rig's calibration


def write_rig_folder(root, dist=(0.0, 0.0, 0.0, 0.0, 0.0)) -> list[Camera]:
    """A deployed rig: dataset.yaml + calibrations/ of 2 cameras over a 6 x 4 m area, nothing else."""
    layout = Layout(
        name="myrig",
        camera_names=("left", "right"),
        image_dirs=("C1", "C2"),
        grid=WorldGrid(origin=(0.0, 0.0), cell=0.05, nx=120, ny=80),
        calibration_size=CAL,
        unit="cm",
        depth_sign=1,
        frame_rate=5.0,
    )
    cams = [
        replace(Camera.look_at("left", (-3.0, -3.0, 3.5), (3.0, 2.0, 0.0), focal=110.0, size=CAL), dist=np.asarray(dist)),
        replace(Camera.look_at("right", (9.0, -3.0, 4.0), (3.0, 2.0, 0.0), focal=130.0, size=CAL), dist=np.asarray(dist)),
    ]
    for cam in cams:
        write_camera(root, layout, cam)
    layout.to_yaml(root / "dataset.yaml")
    return cams


def test_a_rig_folder_is_rendered_at_its_calibration_size_on_its_area(tmp_path):
    rig_dir = tmp_path / "rig"
    cams = write_rig_folder(rig_dir, dist=(-0.2, 0.05, 0.0, 0.0, 0.0))
    out = synthesize(str(rig_dir), tmp_path / "out", frames=3, image_scale=0.5, num_people=4, workers=1, progress=False)
    index = load_index(out, read_rig(rig_dir)[0])
    assert index.frames == [0, 1, 2] and index.image_size == (48, 80)
    for cam, got in zip(cams, index.cameras):
        np.testing.assert_allclose(got.K, cam.K, atol=1e-9)
        np.testing.assert_allclose(got.centre, cam.centre, atol=1e-6)  # written in cm, read back in m
        assert not got.distorted  # pinhole renders: the undistorted images of the rig's cameras
    xy = np.concatenate([index.annotation(f).xy for f in index.frames])
    assert len(xy) == 12 and (xy >= 0).all() and (xy[:, 0] <= 6.0).all() and (xy[:, 1] <= 4.0).all()
    assert (out / "silhouettes" / "rendered" / "C2" / "00000002.png").is_file()


def test_the_random_rig_is_seeded_and_varied():
    a, b, a2 = load_rig("random", 5, seed=1), load_rig("random", 5, seed=2), load_rig("random", 5, seed=1)
    centres = np.array([c.centre for c in a.cameras])
    np.testing.assert_allclose(centres, [c.centre for c in a2.cameras])
    assert not np.allclose(centres, [c.centre for c in b.cameras])
    mid = np.array([[6.0, 6.0, 0.0]])
    for rig in (a, b):
        heights = np.array([c.centre[2] for c in rig.cameras])
        dist = np.array([np.hypot(*(c.centre[:2] - 6.0)) for c in rig.cameras])
        focal = np.array([c.K[0, 0] / c.image_size[1] for c in rig.cameras])
        assert (RANDOM_HEIGHT[0] <= heights).all() and (heights <= RANDOM_HEIGHT[1]).all() and np.ptp(heights) > 0.5
        assert (RANDOM_DISTANCE[0] <= dist).all() and (dist <= RANDOM_DISTANCE[1]).all()
        assert (RANDOM_FOCAL[0] <= focal).all() and (focal <= RANDOM_FOCAL[1]).all() and np.ptp(focal) > 0.05
        for cam in rig.cameras:  # every camera sees the middle of the area
            (u, v), depth = cam.project(mid)[0][0], cam.project(mid)[1][0]
            H, W = cam.image_size
            assert depth > 0 and 0 <= u < W and 0 <= v < H


def test_rig_random_renders(tmp_path):
    out = synthesize("random", tmp_path / "r", frames=2, image_scale=0.05, seed=3, num_people=2, ring_cameras=2, workers=1, progress=False)
    index = load_index(out, read_rig(out)[0])
    assert index.num_views == 2 and index.frames == [0, 1]


def test_bad_rig_folders_fail_before_rendering_naming_the_file(tmp_path):
    with pytest.raises(ConfigError, match="no rig given"):
        load_rig(None)  # experiment=own_rig without rig=
    with pytest.raises(DatasetError, match="nowhere.*neither a packaged rig"):
        load_rig(str(tmp_path / "nowhere"))
    rig_dir = tmp_path / "rig"
    write_rig_folder(rig_dir)
    (rig_dir / "calibrations" / "extrinsic" / "extr_right.xml").unlink()
    with pytest.raises(DatasetError, match=r"extr_right\.xml: calibration file is missing"):
        synthesize(str(rig_dir), tmp_path / "out", frames=1, workers=1, progress=False)
    assert not (tmp_path / "out").exists()
    (rig_dir / "dataset.yaml").write_text("cameras: [\n")
    proc = run_cli(["synth", f"rig={rig_dir}", f"out={tmp_path / 'out'}"], check=False, timeout=300)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and "dataset.yaml" in lines[0] and "Traceback" not in proc.stderr, proc.stderr
