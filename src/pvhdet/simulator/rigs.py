"""The camera rigs a synthetic dataset is rendered on, and the packaged files they come from.

``wildtrack`` and ``multiviewx`` are the real, packaged calibrations; ``ring`` is ``n`` cameras
at 3 m height on a circle around a 12 x 12 m square, looking at its centre. Cameras are at the
calibration's full image size, in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import numpy as np

from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, Layout, read_camera
from pvhdet.geometry import Camera, WorldGrid

RIGS = ("wildtrack", "multiviewx", "ring")
FRAME_DT = 0.5  # seconds between the simulated walkers' frames (Wildtrack's annotated frames are 2 fps)
RING_SIZE = 12.0  # side of the ring rig's square, metres
RING_RADIUS = 10.0  # camera distance from the square's centre, metres
RING_HEIGHT = 3.0  # camera height, metres
RING_CALIBRATION_SIZE = (720, 1280)  # (H, W) pixels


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


def resource_path(*parts: str) -> Path:
    """A packaged file or folder under ``pvhdet/resources`` (pvhdet is installed as plain files)."""
    return Path(str(files("pvhdet").joinpath("resources", *parts)))


def _grid_area(grid: WorldGrid) -> tuple[float, float, float, float]:
    """The extent of the positionID nodes (the last node included)."""
    x0, x1, y0, y1 = grid.extent
    return (x0, x1 - grid.cell, y0, y1 - grid.cell)


def ring_rig(num_cameras: int) -> Rig:
    """``num_cameras`` cameras at 3 m height on a circle around the 12 x 12 m square [0, 12]^2."""
    if num_cameras < 1:
        raise ValueError(f"ring_cameras must be >= 1, got {num_cameras}")
    grid = WorldGrid(origin=(0.0, 0.0), cell=0.025, nx=int(RING_SIZE / 0.025), ny=int(RING_SIZE / 0.025))
    names = tuple(f"Cam{i + 1}" for i in range(num_cameras))
    layout = Layout(
        name="ring",
        camera_names=names,
        image_dirs=tuple(f"C{i + 1}" for i in range(num_cameras)),
        grid=grid,
        calibration_size=RING_CALIBRATION_SIZE,  # the other fields: Layout's defaults (m, OpenCV XML, PNG)
        frame_rate=1.0 / FRAME_DT,  # the walkers move FRAME_DT per frame number
    )
    c = RING_SIZE / 2
    cameras = []
    for i, name in enumerate(names):
        az = math.pi / 4 + 2 * math.pi * i / num_cameras
        centre = np.array([c + RING_RADIUS * math.cos(az), c + RING_RADIUS * math.sin(az), RING_HEIGHT])
        cameras.append(Camera.look_at(name, centre, np.array([c, c, 0.0]), focal=700.0, size=RING_CALIBRATION_SIZE))
    return Rig("ring", layout, tuple(cameras), _grid_area(grid), None, default_frames=60, default_people=10)


def load_rig(name: str, ring_cameras: int = 4) -> Rig:
    """The rig ``name`` (one of :data:`RIGS`); ``ring_cameras`` applies to ``ring`` only."""
    if name == "ring":
        return ring_rig(ring_cameras)
    if name not in RIGS:
        raise ValueError(f"unknown rig {name!r}; expected one of {', '.join(RIGS)}")
    layout = {"wildtrack": WILDTRACK, "multiviewx": MULTIVIEWX}[name]
    root = resource_path(name)
    cameras = tuple(read_camera(root, layout, v) for v in range(layout.num_views))
    if name == "wildtrack":
        return Rig(name, layout, cameras, _grid_area(layout.grid), name, default_frames=400, default_people=None, max_frames=400)
    return Rig(name, layout, cameras, _grid_area(layout.grid), name, default_frames=400, default_people=40)
