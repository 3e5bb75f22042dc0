"""The camera rigs a synthetic dataset is rendered on.

- ``wildtrack`` and ``multiviewx``: the real, packaged calibrations;
- ``ring``: ``n`` cameras at 3 m height on a circle around a 12 x 12 m square, looking at its centre;
- ``random``: a seeded sample of ``n`` cameras around a 12 x 12 m square at varied heights,
  distances, headings, tilts and focal lengths (one rig per seed: render several seeds to train
  across rigs);
- a rig folder (any other value, a path): ``dataset.yaml`` + ``calibrations/`` as ``pvhdet video``
  reads it (:func:`pvhdet.data.formats.read_rig`), walkers on its positionID grid.

Cameras are at the calibration's full image size, in metres. The images are rendered by the
pinhole model, so a rig's lens distortion is not drawn: they are the *undistorted* images of its
cameras, and the dataset's calibrations say so (zero distortion, same K), which is what the
readers turn the real camera's images into.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, Layout, read_camera, read_rig
from pvhdet.errors import ConfigError, DatasetError
from pvhdet.geometry import Camera, WorldGrid
from pvhdet.resources import resource_path

RIGS = ("wildtrack", "multiviewx", "ring", "random")  # named rigs; any other value is a rig folder
FRAME_DT = 0.5  # seconds between the simulated walkers' frames (Wildtrack's annotated frames are 2 fps)
RING_SIZE = 12.0  # side of the ring rig's square, metres
RING_RADIUS = 10.0  # camera distance from the square's centre, metres
RING_HEIGHT = 3.0  # camera height, metres
RING_CALIBRATION_SIZE = (720, 1280)  # (H, W) pixels
FOLDER_FRAMES, FOLDER_PEOPLE = 60, 10  # defaults of a rig folder (and of the random rig)
# rig=random: the ranges each camera is drawn from (uniform)
RANDOM_HEIGHT = (2.0, 8.0)  # camera height, metres
RANDOM_DISTANCE = (7.0, 16.0)  # horizontal distance from the square's centre, metres
RANDOM_AIM = 3.0  # the aim point is within this many metres of the centre (heading and tilt vary)
RANDOM_FOCAL = (0.55, 1.1)  # focal length, in image widths (horizontal field of view 86..49 deg)


@dataclass(frozen=True)
class Rig:
    """A camera rig and its walkable area. ``calibration_resource`` names the packaged folder whose
    ``calibrations/`` are copied byte-for-byte, or is None when the cameras are written with
    ``formats.write_camera``."""

    name: str
    layout: Layout
    cameras: tuple[Camera, ...]  # calibration size, metres
    area: tuple[float, float, float, float]  # xmin, xmax, ymin, ymax of the ground grid, metres
    calibration_resource: str | None
    default_frames: int
    default_people: int | None  # None: people come from real annotations
    max_frames: int | None = None  # frames available (real annotations), None: any number
    key: str = ""  # what names the rig in a dataset's parameters (default: name); a folder's adds its files' digest

    def __post_init__(self) -> None:
        object.__setattr__(self, "key", self.key or self.name)


def _grid_area(grid: WorldGrid) -> tuple[float, float, float, float]:
    """The extent of the positionID nodes (the last node included)."""
    x0, x1, y0, y1 = grid.extent
    return (x0, x1 - grid.cell, y0, y1 - grid.cell)


def ring_rig(num_cameras: int) -> Rig:
    """``num_cameras`` cameras at 3 m height on a circle around the 12 x 12 m square [0, 12]^2."""
    if num_cameras < 1:
        raise ConfigError(f"ring_cameras must be >= 1, got {num_cameras}")
    layout = _square_layout("ring", num_cameras, RING_CALIBRATION_SIZE)
    names = layout.camera_names
    c = RING_SIZE / 2
    cameras = []
    for i, name in enumerate(names):
        az = math.pi / 4 + 2 * math.pi * i / num_cameras
        centre = np.array([c + RING_RADIUS * math.cos(az), c + RING_RADIUS * math.sin(az), RING_HEIGHT])
        cameras.append(Camera.look_at(name, centre, np.array([c, c, 0.0]), focal=700.0, size=RING_CALIBRATION_SIZE))
    return Rig("ring", layout, tuple(cameras), _grid_area(layout.grid), None, default_frames=60, default_people=10)


def _square_layout(name: str, num_cameras: int, calibration_size: tuple[int, int]) -> Layout:
    """The layout of a synthetic ``num_cameras`` rig on the ``RING_SIZE`` square ``[0, 12]^2``."""
    grid = WorldGrid(origin=(0.0, 0.0), cell=0.025, nx=int(RING_SIZE / 0.025), ny=int(RING_SIZE / 0.025))
    return Layout(
        name=name,
        camera_names=tuple(f"Cam{i + 1}" for i in range(num_cameras)),
        image_dirs=tuple(f"C{i + 1}" for i in range(num_cameras)),
        grid=grid,
        calibration_size=calibration_size,  # the other fields: Layout's defaults (m, OpenCV XML, PNG)
        frame_rate=1.0 / FRAME_DT,  # the walkers move FRAME_DT per frame number
    )


def random_rig(num_cameras: int, seed: int) -> Rig:
    """``num_cameras`` cameras drawn from ``seed`` around the 12 x 12 m square ``[0, 12]^2``: each at
    a random heading around the square, distance ``RANDOM_DISTANCE`` from its centre, height
    ``RANDOM_HEIGHT``, aimed at a ground point within ``RANDOM_AIM`` of the centre (so the tilt
    follows from height, distance and aim) with focal length ``RANDOM_FOCAL`` image widths, at
    ``RING_CALIBRATION_SIZE``. Headings are spread (one per sector, jittered) so the area is seen
    from all sides, as a real rig would."""
    if num_cameras < 1:
        raise ConfigError(f"ring_cameras (the camera count of rig=random) must be >= 1, got {num_cameras}")
    rng = np.random.default_rng([seed, 11])
    layout = _square_layout("random", num_cameras, RING_CALIBRATION_SIZE)
    c = RING_SIZE / 2
    H, W = RING_CALIBRATION_SIZE
    start = rng.uniform(0, 2 * math.pi)
    cameras = []
    for i, name in enumerate(layout.camera_names):
        az = start + 2 * math.pi * (i + rng.uniform(-0.3, 0.3)) / num_cameras
        d, h = rng.uniform(*RANDOM_DISTANCE), rng.uniform(*RANDOM_HEIGHT)
        centre = np.array([c + d * math.cos(az), c + d * math.sin(az), h])
        target = np.array([c + rng.uniform(-RANDOM_AIM, RANDOM_AIM), c + rng.uniform(-RANDOM_AIM, RANDOM_AIM), 0.0])
        cameras.append(Camera.look_at(name, centre, target, focal=rng.uniform(*RANDOM_FOCAL) * W, size=(H, W)))
    return Rig("random", layout, tuple(cameras), _grid_area(layout.grid), None, FOLDER_FRAMES, FOLDER_PEOPLE, key=f"random:{seed}")


def _digest(root: Path, layout: Layout) -> str:
    """sha256 (first 16 hex digits) of a rig folder's dataset.yaml and the calibration files it names."""
    h = hashlib.sha256()
    calib = root / "calibrations"
    files = [root / "dataset.yaml"] + [
        calib / d / f"{kind}_{n}.xml" for n in layout.camera_names for d, kind in ((layout.intrinsic_dir, "intr"), ("extrinsic", "extr"))
    ]
    for f in files:
        if f.is_file():
            h.update(f.name.encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def folder_rig(root: Path | str) -> Rig:
    """The rig in folder ``root`` (``dataset.yaml`` + ``calibrations/``, as ``pvhdet video`` reads
    it; images and annotations are not needed): its cameras at their calibration size, walkers on
    its positionID grid. Raises DatasetError naming the file at fault."""
    root = Path(root).expanduser().resolve()
    layout, cameras = read_rig(root)
    return Rig(
        layout.name, layout, tuple(cameras), _grid_area(layout.grid), None, FOLDER_FRAMES, FOLDER_PEOPLE, key=f"{root}@{_digest(root, layout)}"
    )


def load_rig(name: str | None, ring_cameras: int = 4, seed: int = 0) -> Rig:
    """The rig ``name``: one of :data:`RIGS`, or the path of a rig folder (:func:`folder_rig`).
    ``ring_cameras`` is the camera count of ``ring`` and ``random``; ``seed`` draws ``random``."""
    if name is None or str(name).strip() == "":
        raise ConfigError("no rig given: rig=<wildtrack|multiviewx|ring|random|a folder with dataset.yaml and calibrations/>")
    name = str(name)
    if name == "ring":
        return ring_rig(ring_cameras)
    if name == "random":
        return random_rig(ring_cameras, seed)
    if name not in RIGS:
        path = Path(name).expanduser()
        if not path.is_dir():
            raise DatasetError(path, f"rig is neither a packaged rig ({', '.join(RIGS)}) nor a folder with dataset.yaml and calibrations/")
        return folder_rig(path)
    layout = {"wildtrack": WILDTRACK, "multiviewx": MULTIVIEWX}[name]
    root = resource_path(name)
    cameras = tuple(read_camera(root, layout, v) for v in range(layout.num_views))
    if name == "wildtrack":
        return Rig(name, layout, cameras, _grid_area(layout.grid), name, default_frames=400, default_people=None, max_frames=400)
    return Rig(name, layout, cameras, _grid_area(layout.grid), name, default_frames=400, default_people=40)
