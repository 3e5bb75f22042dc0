"""Rendering any rig: a rig folder as ``pvhdet video`` reads it, and the seeded random rig sampler."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import yaml

from pvhdet.data.formats import MULTIVIEWX, Layout, load_index, read_rig, write_camera
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.simulator import load_rig, synthesize
from pvhdet.simulator.rigs import RANDOM_DISTANCE, RANDOM_FOCAL, RANDOM_HEIGHT, RANDOM_OUTSIDE, RANDOM_TILT, RANDOM_YAW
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


def measured(camera: Camera, area: tuple[float, float, float, float]) -> dict[str, float]:
    """What a real installer would state of ``camera`` over the ground ``area`` (xmin, xmax, ymin,
    ymax), computed from its K, R, t: metres beyond the area's edge along the line from the area's
    centre, height, tilt below the horizon (degrees), yaw off the direction to the centre
    (degrees), focal length in image widths, horizontal distance to where its optical axis meets
    the ground, and whether that point is inside the area."""
    x0, x1, y0, y1 = area
    centre, half = np.array([(x0 + x1) / 2, (y0 + y1) / 2]), np.array([(x1 - x0) / 2, (y1 - y0) / 2])
    c = camera.centre
    axis = camera.depth_sign * camera.R[2]  # world direction of the optical axis
    out = (c[:2] - centre) / np.linalg.norm(c[:2] - centre)
    edge = min(half[i] / abs(out[i]) for i in range(2) if out[i] != 0)
    ground = c + (-c[2] / axis[2]) * axis  # where the axis meets z = 0
    view, inward = axis[:2] / np.linalg.norm(axis[:2]), -out
    return {
        "outside": float(np.linalg.norm(c[:2] - centre) - edge),
        "height": float(c[2]),
        "tilt": float(np.degrees(np.arcsin(-axis[2] / np.linalg.norm(axis)))),
        "yaw": float(np.degrees(np.arccos(np.clip(view @ inward, -1, 1)))),
        "focal": float(camera.K[0, 0] / camera.image_size[1]),
        "distance": float(np.linalg.norm(ground[:2] - c[:2])),
        "aims_inside": bool(x0 <= ground[0] <= x1 and y0 <= ground[1] <= y1),
    }


RANGES = {
    "outside": RANDOM_OUTSIDE,
    "height": RANDOM_HEIGHT,
    "tilt": RANDOM_TILT,
    "yaw": (0.0, RANDOM_YAW),
    "focal": RANDOM_FOCAL,
    "distance": RANDOM_DISTANCE,
}


def within_ranges(camera: Camera, area) -> bool:
    m = measured(camera, area)
    return m["aims_inside"] and all(lo - 1e-6 <= m[k] <= hi + 1e-6 for k, (lo, hi) in RANGES.items())


@pytest.mark.parametrize("real", ["multiviewx", "wildtrack"])
def test_the_random_ranges_hold_the_real_rigs(real):
    """Every camera of the real rigs, measured from its calibration, lies inside the ranges rig=random draws from."""
    rig = load_rig(real)
    for cam in rig.cameras:
        assert within_ranges(cam, rig.area), (cam.name, measured(cam, rig.area))


def sees_area(camera: Camera, area, step: float = 0.5) -> float:
    """The fraction of the area's ground points (a ``step`` lattice) in the camera's image, in front of it."""
    x0, x1, y0, y1 = area
    xx, yy = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    uv, depth = camera.project(np.stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)], 1))
    H, W = camera.image_size
    inside = (depth > 0) & (uv[:, 0] >= -0.5) & (uv[:, 0] <= W - 0.5) & (uv[:, 1] >= -0.5) & (uv[:, 1] <= H - 0.5)
    return float(inside.mean())


def test_the_random_rig_is_seeded_and_varied():
    """Around the default 12 x 12 m square: a seed gives one rig, other seeds other rigs, every camera
    drawn inside the ranges (as measured from its K, R, t) and seeing part of the square."""
    a, b, a2 = load_rig("random", 5, seed=1), load_rig("random", 5, seed=2), load_rig("random", 5, seed=1)
    centres = np.array([c.centre for c in a.cameras])
    np.testing.assert_allclose(centres, [c.centre for c in a2.cameras])
    assert not np.allclose(centres, [c.centre for c in b.cameras])
    assert a.layout.grid == load_rig("ring", 5).layout.grid and a.key != b.key
    for rig in (a, b):
        heights = np.array([c.centre[2] for c in rig.cameras])
        focal = np.array([c.K[0, 0] / c.image_size[1] for c in rig.cameras])
        assert np.ptp(heights) > 0.5 and np.ptp(focal) > 0.05
        for cam in rig.cameras:
            assert within_ranges(cam, rig.area), measured(cam, rig.area)
            assert sees_area(cam, rig.area) > 0.02


def test_random_area_takes_a_rigs_ground_and_differs_from_its_cameras():
    """random_area=multiviewx: MultiviewX's positionID grid and file naming, 6 cameras unlike its 6 and
    unlike another seed's, each inside the ranges and seeing part of the 25 x 16 m area."""
    real = load_rig("multiviewx")
    rigs = [load_rig("random", 6, seed=k, random_area="multiviewx") for k in range(8)]
    for rig in rigs:
        assert rig.layout.grid == MULTIVIEWX.grid and rig.area == real.area
        assert (rig.layout.annotation_digits, rig.layout.image_digits) == (MULTIVIEWX.annotation_digits, MULTIVIEWX.image_digits)
        assert rig.layout.calibration_size == MULTIVIEWX.calibration_size and rig.layout.num_views == 6
        nearest = [min(np.linalg.norm(c.centre - r.centre) for r in real.cameras) for c in rig.cameras]
        assert max(nearest) > 1.0  # not MultiviewX's cameras
        for cam in rig.cameras:
            assert within_ranges(cam, rig.area), measured(cam, rig.area)
            assert sees_area(cam, rig.area) > 0.02
    keys = {rig.key for rig in rigs}
    assert len(keys) == 8 and all("multiviewx" in k for k in keys)
    first = np.array([c.centre for c in rigs[0].cameras])
    assert all(np.abs(first - [c.centre for c in rig.cameras]).max() > 1.0 for rig in rigs[1:])


def test_random_area_of_a_rig_folder_and_bad_areas(tmp_path):
    """A rig folder's 6 x 4 m area works like a named rig's; random_area is for rig=random only and
    names a rig; an area no camera can aim into (one grid node) is refused in one line."""
    write_rig_folder(tmp_path / "rig")
    rig = load_rig("random", 3, seed=0, random_area=str(tmp_path / "rig"))
    assert rig.layout.grid == read_rig(tmp_path / "rig")[0].grid
    assert all(within_ranges(cam, rig.area) and sees_area(cam, rig.area, step=0.1) > 0.02 for cam in rig.cameras)
    with pytest.raises(ConfigError, match="random_area=multiviewx takes the area of rig=random"):
        load_rig("ring", 3, random_area="multiviewx")
    with pytest.raises(ConfigError, match="random_area=random"):
        load_rig("random", 3, random_area="random")
    point = tmp_path / "point"
    write_rig_folder(point)
    spec = yaml.safe_load((point / "dataset.yaml").read_text())
    (point / "dataset.yaml").write_text(yaml.safe_dump({**spec, "grid": {**spec["grid"], "shape": [1, 1]}}))
    with pytest.raises(ConfigError, match=r"0\.0 x 0\.0 m area .* give random_area a larger one"):
        load_rig("random", 2, random_area=str(point))


def test_rig_random_renders(tmp_path):
    out = synthesize("random", tmp_path / "r", frames=2, image_scale=0.05, seed=3, num_people=2, ring_cameras=2, workers=1, progress=False)
    index = load_index(out, read_rig(out)[0])
    assert index.num_views == 2 and index.frames == [0, 1]


def test_rig_random_around_an_area_renders_on_its_grid(tmp_path):
    """The dataset of random_area=multiviewx reads back with MultiviewX's grid and the drawn cameras;
    the same folder refuses another area (its parameters differ), naming synth.json."""
    options = dict(frames=1, image_scale=0.05, seed=4, num_people=3, ring_cameras=2, workers=1, progress=False)
    out = synthesize("random", tmp_path / "r", random_area="multiviewx", **options)
    index = load_index(out, read_rig(out)[0])
    drawn = load_rig("random", 2, seed=4, random_area="multiviewx")
    assert index.layout.grid == MULTIVIEWX.grid and index.image_size == (54, 96)
    for cam, got in zip(drawn.cameras, index.cameras):
        np.testing.assert_allclose(got.centre, cam.centre, atol=1e-6)
    with pytest.raises(
        DatasetError, match=r"synth\.json: was written with different parameters \(rig: 'random:4@multiviewx' -> 'random:4@wildtrack'"
    ):
        synthesize("random", tmp_path / "r", random_area="wildtrack", **options)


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
