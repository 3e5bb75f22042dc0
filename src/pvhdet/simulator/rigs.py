"""The camera rigs a synthetic dataset is rendered on.

- ``wildtrack`` and ``multiviewx``: the real, packaged calibrations;
- ``ring``: ``n`` cameras at 3 m height on a circle around a 12 x 12 m square, looking at its centre;
- ``random``: a seeded sample of ``n`` cameras around a ground area (the ring's 12 x 12 m square,
  or, with ``random_area``, the area of a named rig or rig folder, whose positionID grid and file
  naming the data then has) at varied positions, heights, headings, tilts and focal lengths, in the
  ranges ``RANDOM_*`` that span the real rigs (one rig per seed: render several seeds to train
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
from dataclasses import dataclass, replace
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
# rig=random: the ranges each camera is drawn from (uniform), wide enough to hold the cameras of
# the real rigs (MultiviewX's 6, Wildtrack's 7, measured from their calibrations, in brackets)
RANDOM_OUTSIDE = (-4.0, 6.0)  # metres beyond the area's edge, along the camera's heading from its centre; < 0: inside [-3.3, 4.9]
RANDOM_HEIGHT = (1.5, 8.0)  # camera height, metres [1.7, 3.4]
RANDOM_TILT = (5.0, 35.0)  # optical axis below the horizon, degrees [8.7, 20.1]
RANDOM_YAW = 45.0  # the optical axis turns up to this many degrees off the direction to the area's centre [39.1]
RANDOM_FOCAL = (0.4, 1.1)  # focal length, in image widths (horizontal field of view 103..49 deg) [0.47, 0.91]
# Kept: a camera whose optical axis meets the ground inside the area (it sees part of it, as every
# real camera does) this many metres away horizontally (height / tan(tilt)) [7.8, 15.4]
RANDOM_DISTANCE = (4.0, 25.0)
RANDOM_TRIES = 1000  # draws per camera before an area is declared too small for these ranges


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

    def annotated_people(self, num_people: int | None) -> bool:
        """Whether a scene of this rig asked for ``num_people`` walkers (None: the rig's default)
        has the rig's real annotated people (the packaged wildtrack rig unless walkers are asked for)."""
        return self.default_people is None and num_people is None


def _grid_area(grid: WorldGrid) -> tuple[float, float, float, float]:
    """The extent of the positionID nodes (the last node included)."""
    x0, x1, y0, y1 = grid.extent
    return (x0, x1 - grid.cell, y0, y1 - grid.cell)


# The ring's (and by default the random rig's) ground area: the square [0, 12]^2 on a 2.5 cm grid.
SQUARE = Layout(
    name="square",
    camera_names=(),
    image_dirs=(),
    grid=WorldGrid(origin=(0.0, 0.0), cell=0.025, nx=int(RING_SIZE / 0.025), ny=int(RING_SIZE / 0.025)),
    calibration_size=RING_CALIBRATION_SIZE,
)


def synthetic_layout(name: str, num_cameras: int, area: Layout) -> Layout:
    """The layout of a synthetic ``num_cameras`` rig on ``area``'s ground: its positionID grid,
    calibration size and frame-number naming; cameras ``Cam1..`` in ``C1..``, written in metres as
    OpenCV XML with visible points at positive depth; the walkers' frame rate."""
    return replace(
        area,
        name=name,
        camera_names=tuple(f"Cam{i + 1}" for i in range(num_cameras)),
        image_dirs=tuple(f"C{i + 1}" for i in range(num_cameras)),
        unit="m",
        intrinsic_dir="intrinsic",
        extrinsic_format="opencv",
        depth_sign=1,
        frame_rate=1.0 / FRAME_DT,  # the walkers move FRAME_DT per frame number
    )


def ring_rig(num_cameras: int) -> Rig:
    """``num_cameras`` cameras at 3 m height on a circle around the 12 x 12 m square [0, 12]^2."""
    if num_cameras < 1:
        raise ConfigError(f"ring_cameras must be >= 1, got {num_cameras}")
    layout = synthetic_layout("ring", num_cameras, SQUARE)
    c = RING_SIZE / 2
    cameras = []
    for i, name in enumerate(layout.camera_names):
        az = math.pi / 4 + 2 * math.pi * i / num_cameras
        centre = np.array([c + RING_RADIUS * math.cos(az), c + RING_RADIUS * math.sin(az), RING_HEIGHT])
        cameras.append(Camera.look_at(name, centre, np.array([c, c, 0.0]), focal=700.0, size=RING_CALIBRATION_SIZE))
    return Rig("ring", layout, tuple(cameras), _grid_area(layout.grid), None, default_frames=60, default_people=10)


def _random_camera(name: str, rng: np.random.Generator, heading: float, area: tuple[float, float, float, float], size: tuple[int, int]) -> Camera:
    """One camera of :func:`random_rig` at ``heading`` (radians) from the centre of ``area`` (xmin,
    xmax, ymin, ymax): drawn until its optical axis meets the ground inside the area within
    ``RANDOM_DISTANCE``, the camera on the heading's side of the centre (ConfigError after
    ``RANDOM_TRIES`` draws: the area is too small)."""
    x0, x1, y0, y1 = area
    centre, half = np.array([(x0 + x1) / 2, (y0 + y1) / 2]), np.array([(x1 - x0) / 2, (y1 - y0) / 2])
    out = np.array([math.cos(heading), math.sin(heading)])
    edge = float(np.min(half / np.maximum(np.abs(out), 1e-12)))  # centre to the area's edge along the heading
    focal = rng.uniform(*RANDOM_FOCAL) * size[1]
    for _ in range(RANDOM_TRIES):
        radius = edge + rng.uniform(*RANDOM_OUTSIDE)  # from the centre; > 0: on the heading's side of it
        height, tilt = rng.uniform(*RANDOM_HEIGHT), math.radians(rng.uniform(*RANDOM_TILT))
        yaw = heading + math.pi + math.radians(rng.uniform(-RANDOM_YAW, RANDOM_YAW))  # pi: facing the centre
        distance = height / math.tan(tilt)
        xy = centre + radius * out
        aim = xy + distance * np.array([math.cos(yaw), math.sin(yaw)])
        if radius > 0 and RANDOM_DISTANCE[0] <= distance <= RANDOM_DISTANCE[1] and x0 <= aim[0] <= x1 and y0 <= aim[1] <= y1:
            return Camera.look_at(name, np.array([*xy, height]), np.array([*aim, 0.0]), focal=focal, size=size)
    raise ConfigError(
        f"rig=random: no camera in {RANDOM_TRIES} draws aims into the {x1 - x0:.1f} x {y1 - y0:.1f} m area "
        f"from {RANDOM_DISTANCE[0]}-{RANDOM_DISTANCE[1]} m away; give random_area a larger one"
    )


def random_rig(num_cameras: int, seed: int, area: Rig | None = None) -> Rig:
    """``num_cameras`` cameras drawn from ``seed`` around the ground area of ``area`` (a rig whose
    positionID grid, calibration size and frame-number naming the rig takes, see
    :func:`synthetic_layout`; None: the 12 x 12 m square ``[0, 12]^2`` at ``RING_CALIBRATION_SIZE``).

    Each camera stands at a heading around the area's centre (one per sector, jittered, so the area
    is seen from all sides as a real rig sees it), ``RANDOM_OUTSIDE`` beyond the area's edge along
    it, ``RANDOM_HEIGHT`` high, its optical axis ``RANDOM_TILT`` below the horizon and up to
    ``RANDOM_YAW`` off the direction to the centre, focal length ``RANDOM_FOCAL`` image widths; a
    draw is kept when that axis meets the ground inside the area ``RANDOM_DISTANCE`` away."""
    if num_cameras < 1:
        raise ConfigError(f"ring_cameras (the camera count of rig=random) must be >= 1, got {num_cameras}")
    rng = np.random.default_rng([seed, 11])
    layout = synthetic_layout("random", num_cameras, SQUARE if area is None else area.layout)
    start = rng.uniform(0, 2 * math.pi)
    cameras = []
    for i, name in enumerate(layout.camera_names):
        heading = start + 2 * math.pi * (i + rng.uniform(-0.3, 0.3)) / num_cameras
        cameras.append(_random_camera(name, rng, heading, _grid_area(layout.grid), layout.calibration_size))
    key = f"random:{seed}@{'square' if area is None else area.key}"
    return Rig("random", layout, tuple(cameras), _grid_area(layout.grid), None, FOLDER_FRAMES, FOLDER_PEOPLE, key=key)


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


def load_rig(name: str | None, ring_cameras: int = 4, seed: int = 0, random_area: str | None = None) -> Rig:
    """The rig ``name``: one of :data:`RIGS`, or the path of a rig folder (:func:`folder_rig`).
    ``ring_cameras`` is the camera count of ``ring`` and ``random``; ``seed`` draws ``random``
    around the area of the rig ``random_area`` (a named rig or a rig folder; None: the square)."""
    if name is None or str(name).strip() == "":
        raise ConfigError("no rig given: rig=<wildtrack|multiviewx|ring|random|a folder with dataset.yaml and calibrations/>")
    name = str(name)
    if random_area is not None and name != "random":
        raise ConfigError(f"random_area={random_area} takes the area of rig=random's cameras; rig={name} has its own")
    if name == "ring":
        return ring_rig(ring_cameras)
    if name == "random":
        if str(random_area) == "random":
            raise ConfigError("random_area=random: name the rig (or rig folder) whose ground area the random cameras look at")
        return random_rig(ring_cameras, seed, None if random_area is None else load_rig(str(random_area)))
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
