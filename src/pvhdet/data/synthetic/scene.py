"""What a synthetic dataset shows: the camera rig, the static world and the people of every frame.

Everything here is a pure function of ``(rig, seed, frames, num_people)``: the same arguments
build the same :class:`Scene` (the renderer then turns it into pixels).

- Rigs (:func:`load_rig`): ``wildtrack`` and ``multiviewx`` are the real, packaged calibrations;
  ``ring`` is ``n`` cameras at 3 m height on a circle around a 12 x 12 m square, looking at its
  centre. Cameras are at the calibration's full image size, in metres.
- People: ``wildtrack`` places the real annotated people of each of the 400 annotated frames
  (``resources/wildtrack/positions.csv``); the other rigs simulate walkers on smooth,
  collision-avoiding paths (goal seeking + social repulsion, :func:`simulate_walkers`).
  Positions are snapped to the rig's 2.5 cm positionID grid, so annotated positions are exact.
  Heading and gait phase follow each person's motion; slow people stand.
- World: a textured ground, static occluders (benches, lamp posts, bins, planters, crates,
  bollards, trees) placed where no person stands and away from the cameras, and a backdrop of
  buildings. All of it is made of convex planar :class:`Face` s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

import cv2
import numpy as np
from scipy.spatial import ConvexHull

from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, Layout, read_camera
from pvhdet.geometry import Camera, WorldGrid

RIGS = ("wildtrack", "multiviewx", "ring")
FRAME_DT = 0.5  # seconds between frames (Wildtrack's annotated frames are 2 fps)
RING_SIZE = 12.0  # side of the ring rig's square, metres
RING_RADIUS = 10.0  # camera distance from the square's centre, metres
RING_HEIGHT = 3.0
RING_CALIBRATION_SIZE = (720, 1280)


# --------------------------------------------------------------------------------------------
# Rigs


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


# --------------------------------------------------------------------------------------------
# People: appearance and motion

SLOTS = ("skin", "hair", "shirt", "shirt2", "trousers", "shoes", "bag", "hat")
FLAGS = ("stripes", "jacket", "backpack", "long_hair", "hat", "short_sleeves", "shorts", "skirt")

_SKIN = np.array([[0.96, 0.80, 0.69], [0.90, 0.72, 0.58], [0.80, 0.60, 0.45], [0.63, 0.45, 0.32], [0.45, 0.31, 0.22], [0.33, 0.22, 0.15]])
_HAIR = np.array([[0.08, 0.07, 0.06], [0.22, 0.14, 0.08], [0.38, 0.25, 0.14], [0.75, 0.62, 0.38], [0.60, 0.60, 0.58], [0.50, 0.22, 0.10]])
_TROUSERS = np.array([[0.20, 0.27, 0.42], [0.13, 0.18, 0.30], [0.10, 0.10, 0.12], [0.40, 0.40, 0.42], [0.70, 0.63, 0.48], [0.35, 0.25, 0.18], [0.35, 0.36, 0.22]])
_SHOES = np.array([[0.08, 0.08, 0.08], [0.85, 0.85, 0.85], [0.30, 0.20, 0.12], [0.20, 0.20, 0.25]])
_FLAG_P = {"stripes": 0.2, "jacket": 0.2, "backpack": 0.2, "long_hair": 0.25, "hat": 0.1, "short_sleeves": 0.35, "shorts": 0.1, "skirt": 0.08}


@dataclass(frozen=True)
class Appearance:
    """Looks of P people (rows). Colours are RGB in [0, 1]; heights in metres."""

    person_id: np.ndarray  # P
    height: np.ndarray  # P, 1.5 .. 1.95
    build: np.ndarray  # P, width factor ~0.9 .. 1.15
    colour: np.ndarray  # P x len(SLOTS) x 3
    flag: np.ndarray  # P x len(FLAGS) bool

    def rows(self, person_id: np.ndarray) -> np.ndarray:
        """Row of each id in ``person_id`` (all must be known)."""
        order = np.argsort(self.person_id)
        idx = order[np.searchsorted(self.person_id, person_id, sorter=order)]
        if not np.array_equal(self.person_id[idx], person_id):
            raise ValueError("unknown person id")
        return idx


def _hsv_colour(rng: np.random.Generator) -> np.ndarray:
    """A clothing colour: a third greys/blacks/whites, the rest any hue, mostly muted."""
    if rng.random() < 0.33:
        v = rng.choice([rng.uniform(0.06, 0.2), rng.uniform(0.3, 0.6), rng.uniform(0.75, 0.95)])
        return np.clip(v + rng.normal(0, 0.02, 3), 0, 1)
    hsv = np.uint8([[[rng.uniform(0, 180), rng.uniform(0.25, 0.85) * 255, rng.uniform(0.2, 0.9) * 255]]])
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float64) / 255.0


def _jitter(rng: np.random.Generator, palette: np.ndarray, sigma: float = 0.03) -> np.ndarray:
    return np.clip(palette[rng.integers(len(palette))] + rng.normal(0, sigma, 3), 0, 1)


def sample_appearance(person_ids: np.ndarray, seed: int) -> Appearance:
    """Looks of each person id, drawn from an RNG of ``(seed, id)`` (independent of the others)."""
    P = len(person_ids)
    height, build = np.zeros(P), np.zeros(P)
    colour = np.zeros((P, len(SLOTS), 3))
    flag = np.zeros((P, len(FLAGS)), bool)
    for n, pid in enumerate(person_ids):
        rng = np.random.default_rng([seed, 1, int(pid)])
        height[n] = np.clip(rng.normal(1.73, 0.09), 1.5, 1.95)
        build[n] = np.clip(rng.normal(1.0, 0.06), 0.88, 1.15)
        flags = {k: rng.random() < p for k, p in _FLAG_P.items()}
        flags["shorts"] &= not flags["skirt"]
        flag[n] = [flags[k] for k in FLAGS]
        shirt = _hsv_colour(rng)
        colour[n] = [
            _jitter(rng, _SKIN, 0.02),
            _jitter(rng, _HAIR),
            shirt,
            np.clip(1.0 - shirt + rng.normal(0, 0.1, 3), 0, 1) if rng.random() < 0.5 else _hsv_colour(rng),
            _jitter(rng, _TROUSERS) if rng.random() < 0.85 else _hsv_colour(rng),
            _jitter(rng, _SHOES),
            _hsv_colour(rng) * 0.6,
            _hsv_colour(rng),
        ]
    return Appearance(np.asarray(person_ids, np.int64), height, build, colour, flag)


@dataclass(frozen=True)
class FramePeople:
    """The people of one frame: ground position on the grid, heading, gait phase and amplitude."""

    frame: int
    person_id: np.ndarray  # N
    xy: np.ndarray  # N x 2 metres, on grid nodes
    yaw: np.ndarray  # N radians, heading direction in the ground plane
    phase: np.ndarray  # N radians, gait cycle
    gait: np.ndarray  # N in [0, 1]: 0 standing, 1 full stride

    def __len__(self) -> int:
        return int(self.person_id.shape[0])


def snap_to_grid(grid: WorldGrid, xy: np.ndarray) -> np.ndarray:
    """Positions (N x 2 metres) of the positionID grid nodes nearest to ``xy``."""
    return grid.world_from_position_id(grid.position_id_from_world(xy)).reshape(-1, 2)


def gait_from_speed(speed: np.ndarray) -> np.ndarray:
    """Stride amplitude in [0, 1] from walking speed (m/s): standing below ~0.25 m/s."""
    return np.clip((np.asarray(speed) - 0.25) / 0.75, 0.0, 1.0)


STRIDE_CYCLE = 1.4  # metres walked per gait cycle (two steps)


def wildtrack_rows() -> np.ndarray:
    """The packaged Wildtrack annotations: M x 3 int rows (frame, personID, positionID)."""
    return np.loadtxt(resource_path("wildtrack", "positions.csv"), delimiter=",", skiprows=1, dtype=np.int64).reshape(-1, 3)


def wildtrack_people(rows: np.ndarray, grid: WorldGrid, num_frames: int, seed: int) -> list[FramePeople]:
    """The annotated people (``rows`` of :func:`wildtrack_rows`) of the first ``num_frames`` frames.

    Velocity is the central difference of each person's positions in the neighbouring annotated
    frames (5 frames = 0.5 s apart); the gait phase advances with the distance walked; standing
    people keep their last walking direction (initially a direction drawn from ``(seed, id)``).
    """
    frames = np.unique(rows[:, 0])
    if num_frames > len(frames):
        raise ValueError(f"frames={num_frames}: the wildtrack rig has {len(frames)} annotated frames")
    step = int(np.min(np.diff(frames)))
    xy_all = grid.world_from_position_id(rows[:, 2])
    where = {(int(f), int(p)): i for i, (f, p) in enumerate(rows[:, :2])}
    yaw, phase, speed = np.zeros(len(rows)), np.zeros(len(rows)), np.zeros(len(rows))
    for pid in np.unique(rows[:, 1]):
        idx = np.flatnonzero(rows[:, 1] == pid)
        idx = idx[np.argsort(rows[idx, 0])]
        heading = np.random.default_rng([seed, 2, int(pid)]).uniform(-math.pi, math.pi)
        walked = 0.0
        for i in idx:
            f = int(rows[i, 0])
            prev, nxt = where.get((f - step, int(pid))), where.get((f + step, int(pid)))
            a, b = (prev if prev is not None else i), (nxt if nxt is not None else i)
            span = (int(rows[b, 0]) - int(rows[a, 0])) / step * FRAME_DT
            v = (xy_all[b] - xy_all[a]) / span if span > 0 else np.zeros(2)
            speed[i] = float(np.hypot(*v))
            if speed[i] > 0.25:
                heading = math.atan2(v[1], v[0])
            if prev is not None:
                walked += float(np.hypot(*(xy_all[i] - xy_all[prev])))
            yaw[i] = heading
            phase[i] = 2 * math.pi * walked / STRIDE_CYCLE
    out = []
    for f in frames[:num_frames]:
        sel = np.flatnonzero(rows[:, 0] == f)
        out.append(FramePeople(int(f), rows[sel, 1].copy(), xy_all[sel], yaw[sel], phase[sel], gait_from_speed(speed[sel])))
    return out


@dataclass(frozen=True)
class Obstacle:
    """A static occluder's footprint for path planning: centre (x, y) and radius, metres."""

    xy: tuple[float, float]
    radius: float


def _free_point(
    rng: np.random.Generator, area, margin: float, others: np.ndarray, min_dist: float, obstacles: list[Obstacle], clearance: float
) -> np.ndarray:
    """A uniformly drawn point of ``area`` (shrunk by ``margin``) away from ``others`` and ``obstacles``."""
    x0, x1, y0, y1 = area
    for _ in range(2000):
        p = np.array([rng.uniform(x0 + margin, x1 - margin), rng.uniform(y0 + margin, y1 - margin)])
        if len(others) and np.min(np.hypot(*(others - p).T)) < min_dist:
            continue
        if any(math.hypot(p[0] - o.xy[0], p[1] - o.xy[1]) < o.radius + clearance for o in obstacles):
            continue
        return p
    raise ValueError(f"cannot place a person in area {area}: it is too crowded")


def simulate_walkers(area, obstacles: list[Obstacle], num_people: int, num_frames: int, seed: int) -> list[FramePeople]:
    """``num_people`` walkers over ``num_frames`` frames (``FRAME_DT`` apart) inside ``area``.

    Each walker heads for a random goal at its preferred speed (0.8..1.5 m/s), pauses there now
    and then, and picks a new goal when it arrives or gets stuck. A social-force repulsion from
    other walkers, obstacles and the area's border, plus a hard 0.55 m separation, keeps paths
    collision-free; velocities are low-pass filtered, so paths are smooth.
    """
    rng = np.random.default_rng([seed, 3])
    P, sub, dt = num_people, 5, FRAME_DT / 5
    pos = np.zeros((0, 2))
    for _ in range(P):
        pos = np.vstack([pos, _free_point(rng, area, 0.6, pos, 0.9, obstacles, 0.5)])
    pref = rng.uniform(0.8, 1.5, P)
    goal = np.stack([_free_point(rng, area, 0.6, np.zeros((0, 2)), 0, obstacles, 0.6) for _ in range(P)]) if P else np.zeros((0, 2))
    wait = np.where(rng.random(P) < 0.2, rng.uniform(0, 6, P), 0.0)
    vel = np.zeros((P, 2))
    yaw = rng.uniform(-math.pi, math.pi, P)
    walked = np.zeros(P)
    progress_ref, progress_t = pos.copy(), np.zeros(P)
    obs_xy = np.array([o.xy for o in obstacles]).reshape(-1, 2)
    obs_r = np.array([o.radius for o in obstacles])
    x0, x1, y0, y1 = area
    states = []
    for _ in range(num_frames):
        states.append((pos.copy(), yaw.copy(), walked.copy(), np.hypot(*vel.T).copy()))
        for _ in range(sub):
            to_goal = goal - pos
            dist = np.hypot(*to_goal.T)
            desired = np.where((wait > 0)[:, None], 0.0, to_goal / np.maximum(dist, 1e-6)[:, None] * pref[:, None])
            force = (desired - vel) / 0.6
            if P > 1:
                d = pos[:, None] - pos[None]  # P x P x 2
                r = np.hypot(d[..., 0], d[..., 1]) + np.eye(P) * 1e3
                push = 1.5 * np.exp((0.6 - r) / 0.3) * (r < 2.5)
                force += (push[..., None] * d / r[..., None]).sum(1)
            if len(obstacles):
                d = pos[:, None] - obs_xy[None]
                r = np.maximum(np.hypot(d[..., 0], d[..., 1]), 1e-6)
                push = 3.0 * np.exp((obs_r[None] + 0.35 - r) / 0.25) * (r < obs_r[None] + 2.0)
                away = d / r[..., None]
                tangent = np.stack([-away[..., 1], away[..., 0]], -1)
                side = np.sign(np.einsum("pok,pk->po", tangent, to_goal) + 1e-9)
                force += ((push[..., None]) * (away + 0.7 * side[..., None] * tangent)).sum(1)
            for lo, hi, k in ((x0, x1, 0), (y0, y1, 1)):
                force[:, k] += 2.0 * (np.exp((lo + 0.5 - pos[:, k]) / 0.2) - np.exp((pos[:, k] - hi + 0.5) / 0.2))
            vel = vel + np.clip(force, -4, 4) * dt
            speed = np.hypot(*vel.T)
            vel *= (np.minimum(speed, 1.3 * pref) / np.maximum(speed, 1e-9))[:, None]
            new = pos + vel * dt
            new[:, 0] = np.clip(new[:, 0], x0 + 0.3, x1 - 0.3)
            new[:, 1] = np.clip(new[:, 1], y0 + 0.3, y1 - 0.3)
            new = _separate(new, 0.55)
            step = new - pos
            walked += np.hypot(*step.T)
            moving = np.hypot(*vel.T) > 0.2
            yaw = np.where(moving, np.arctan2(vel[:, 1], vel[:, 0]), yaw)
            pos = new
            wait = np.maximum(wait - dt, 0.0)
            progress_t += dt
            arrived = dist < 0.5
            stuck = (progress_t > 6.0) & (np.hypot(*(pos - progress_ref).T) < 1.0)
            for n in np.flatnonzero(arrived | stuck):
                goal[n] = _free_point(rng, area, 0.6, np.zeros((0, 2)), 0, obstacles, 0.6)
                if arrived[n] and rng.random() < 0.3:
                    wait[n] = rng.uniform(1.0, 5.0)
            reset = arrived | stuck | (progress_t > 6.0)
            progress_ref[reset], progress_t[reset] = pos[reset], 0.0
    return [
        FramePeople(f, np.arange(P, dtype=np.int64), p, y, 2 * math.pi * w / STRIDE_CYCLE, gait_from_speed(s))
        for f, (p, y, w, s) in enumerate(states)
    ]


def _separate(pos: np.ndarray, min_dist: float, iterations: int = 3) -> np.ndarray:
    """Push apart pairs of points closer than ``min_dist`` (equal and opposite moves)."""
    P = len(pos)
    if P < 2:
        return pos
    pos = pos.copy()
    for _ in range(iterations):
        d = pos[:, None] - pos[None]
        r = np.hypot(d[..., 0], d[..., 1]) + np.eye(P) * 1e3
        overlap = np.maximum(min_dist - r, 0.0)
        if not overlap.any():
            break
        pos += 0.5 * (overlap[..., None] * d / np.maximum(r, 1e-6)[..., None]).sum(1)
    return pos


def snap_people(grid: WorldGrid, people: list[FramePeople]) -> list[FramePeople]:
    """The same people with positions moved onto the nearest positionID grid node."""
    return [FramePeople(p.frame, p.person_id, snap_to_grid(grid, p.xy), p.yaw, p.phase, p.gait) for p in people]


# --------------------------------------------------------------------------------------------
# Static world: convex planar faces


@dataclass(frozen=True)
class Face:
    """A convex planar polygon, vertices k x 3 counter-clockwise seen from its front (outside).

    ``texture`` (h x w x 3 uint8 RGB, optional) is laid on the plane with texel (0, 0) at
    ``vertices[0]``, columns along ``vertices[1] - vertices[0]`` and rows along the in-plane
    direction ``normal x u``, ``texel`` metres per texel, its colours times ``albedo``.
    ``occludes``: people behind it are hidden (False for the ground). Faces are seen from
    their front only (back faces are culled).
    """

    vertices: np.ndarray
    albedo: np.ndarray  # RGB in [0, 1]
    texture: np.ndarray | None = None
    texel: float = 0.05
    occludes: bool = True

    @property
    def normal(self) -> np.ndarray:
        v = self.vertices
        n = np.cross(v[1] - v[0], v[2] - v[0])
        return n / np.linalg.norm(n)


@dataclass(frozen=True)
class Solid:
    """A convex static object; ``shadow`` says whether it casts a shadow on the ground."""

    faces: tuple[Face, ...]
    shadow: bool = True

    @property
    def vertices(self) -> np.ndarray:
        return np.concatenate([f.vertices for f in self.faces])


def convex_solid(
    points: np.ndarray, albedo: np.ndarray, textures: dict[int, tuple[np.ndarray, float]] | None = None, shadow: bool = True
) -> Solid:
    """The convex hull of ``points`` (N x 3) as a Solid, coplanar facets merged into polygons.

    ``textures`` maps a facet's outward normal direction index (0..5 for +x, -x, +y, -y, +z, -z,
    used for boxes) to (texture, texel).
    """
    hull = ConvexHull(points)
    centre = points.mean(0)
    faces, done = [], np.zeros(len(hull.equations), bool)
    for i, eq in enumerate(hull.equations):
        if done[i]:
            continue
        same = np.flatnonzero(np.all(np.abs(hull.equations - eq) < 1e-7, axis=1))
        done[same] = True
        n = eq[:3]
        verts = np.unique(hull.simplices[same].reshape(-1))
        poly = points[verts]
        c = poly.mean(0)
        u = poly[0] - c
        u /= np.linalg.norm(u)
        w = np.cross(n, u)
        order = np.argsort(np.arctan2((poly - c) @ w, (poly - c) @ u))
        poly = poly[order]
        if np.dot(np.cross(poly[1] - poly[0], poly[2] - poly[0]), c - centre) < 0:
            poly = poly[::-1]
        tex = None
        if textures:
            axis = int(np.argmax(np.abs(n)))
            key = 2 * axis + (0 if n[axis] > 0 else 1)
            if key in textures:
                tex = textures[key]
        if tex is None:
            faces.append(Face(poly, albedo))
        else:
            faces.append(Face(_texture_origin_first(poly), albedo, tex[0], tex[1]))
    return Solid(tuple(faces), shadow)


def _texture_origin_first(poly: np.ndarray) -> np.ndarray:
    """Rotate a vertical face's counter-clockwise vertex list to start at its top-right corner
    seen from outside: the first edge then runs left along the top and ``normal x u`` points
    down, so texture row 0 is the top (columns mirror left-right, which facades do not mind)."""
    n = np.cross(poly[1] - poly[0], poly[2] - poly[0])
    right = np.cross(-n, [0.0, 0.0, 1.0])  # the viewer's right, looking at the face along -n
    right /= max(np.linalg.norm(right), 1e-9)
    k = int(np.argmax(np.round(poly[:, 2], 6) * 1e6 + poly @ right))
    return np.roll(poly, -k, axis=0)


def box(centre_xy, yaw: float, size, albedo, z0: float = 0.0, textures=None, shadow: bool = True) -> Solid:
    """An oriented box, ``size`` = (length along yaw, width, height), bottom at ``z0``."""
    lx, ly, lz = size
    c, s = math.cos(yaw), math.sin(yaw)
    corners = np.array([[sx * lx / 2, sy * ly / 2, z] for sx in (-1, 1) for sy in (-1, 1) for z in (z0, z0 + lz)])
    x = centre_xy[0] + c * corners[:, 0] - s * corners[:, 1]
    y = centre_xy[1] + s * corners[:, 0] + c * corners[:, 1]
    world = np.stack([x, y, corners[:, 2]], 1)
    return convex_solid(world, np.asarray(albedo, float), textures, shadow)


def prism(centre_xy, radius: float, z0: float, z1: float, albedo, sides: int = 10, top_radius: float | None = None) -> Solid:
    """A vertical ``sides``-gon prism (a cylinder), optionally tapering to ``top_radius``."""
    top = radius if top_radius is None else top_radius
    a = np.arange(sides) * 2 * math.pi / sides
    ring = np.stack([np.cos(a), np.sin(a)], 1)
    pts = np.concatenate([
        np.column_stack([centre_xy[0] + radius * ring[:, 0], centre_xy[1] + radius * ring[:, 1], np.full(sides, z0)]),
        np.column_stack([centre_xy[0] + top * ring[:, 0], centre_xy[1] + top * ring[:, 1], np.full(sides, z1)]),
    ])
    return convex_solid(pts, np.asarray(albedo, float))


def blob(centre, radii, albedo, rng: np.random.Generator, points: int = 40) -> Solid:
    """A bumpy ellipsoid (bush, tree crown): the hull of jittered points on an ellipsoid."""
    d = rng.normal(size=(points, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    pts = np.asarray(centre) + d * np.asarray(radii) * rng.uniform(0.85, 1.0, (points, 1))
    return convex_solid(pts, np.asarray(albedo, float))


def make_occluder(kind: str, xy: np.ndarray, rng: np.random.Generator) -> tuple[list[Solid], float]:
    """The solids of one static occluder of ``kind`` at ``xy`` and its footprint radius."""
    yaw = rng.uniform(0, math.pi)
    c, s = math.cos(yaw), math.sin(yaw)
    along = np.array([c, s])
    across = np.array([-s, c])
    if kind == "bench":
        wood = np.array([0.45, 0.30, 0.18]) * rng.uniform(0.8, 1.2)
        metal = np.array([0.18, 0.2, 0.22])
        L = rng.uniform(1.4, 2.0)
        solids = [box(xy, yaw, (L, 0.45, 0.06), wood, z0=0.42), box(xy - 0.2 * across, yaw, (L, 0.06, 0.4), wood, z0=0.5)]
        solids += [box(xy + k * (L / 2 - 0.1) * along, yaw, (0.06, 0.45, 0.42), metal) for k in (-1, 1)]
        return solids, L / 2 + 0.1
    if kind == "lamp":
        h = rng.uniform(3.5, 4.8)
        grey = np.array([0.25, 0.26, 0.28]) * rng.uniform(0.8, 1.3)
        return [prism(xy, 0.07, 0.0, h, grey, top_radius=0.05), box(xy, yaw, (0.35, 0.35, 0.25), grey * 0.8, z0=h)], 0.2
    if kind == "bin":
        col = np.array([[0.15, 0.35, 0.2], [0.2, 0.2, 0.22], [0.55, 0.5, 0.45]])[rng.integers(3)]
        return [prism(xy, rng.uniform(0.22, 0.3), 0.0, rng.uniform(0.8, 1.0), col)], 0.35
    if kind == "bollard":
        return [prism(xy, 0.1, 0.0, rng.uniform(0.8, 1.0), np.array([0.3, 0.3, 0.32]) * rng.uniform(0.8, 1.5), sides=8)], 0.2
    if kind == "planter":
        side = rng.uniform(0.9, 1.4)
        stone = np.array([0.55, 0.52, 0.48]) * rng.uniform(0.8, 1.1)
        green = np.array([0.18, 0.35, 0.12]) * rng.uniform(0.8, 1.2)
        h = rng.uniform(0.45, 0.7)
        bush = blob([xy[0], xy[1], h + 0.35], [side * 0.45, side * 0.45, 0.45], green, rng)
        return [box(xy, yaw, (side, side, h), stone), bush], side * 0.75
    if kind == "crate":
        a = rng.uniform(0.6, 1.2)
        col = np.array([[0.55, 0.42, 0.25], [0.35, 0.4, 0.5], [0.6, 0.3, 0.2], [0.7, 0.7, 0.65]])[rng.integers(4)]
        solids = [box(xy, yaw, (a, a * rng.uniform(0.7, 1.0), a * rng.uniform(0.6, 1.0)), col)]
        return solids, a * 0.75
    if kind == "tree":
        h = rng.uniform(2.4, 3.2)
        trunk = prism(xy, 0.14, 0.0, h + 0.5, np.array([0.3, 0.22, 0.15]), sides=8, top_radius=0.1)
        r = rng.uniform(1.3, 2.2)
        crown = blob([xy[0], xy[1], h + r * 0.8], [r, r, r * 0.9], np.array([0.16, 0.32, 0.12]) * rng.uniform(0.8, 1.2), rng, points=60)
        return [trunk, crown], 0.3
    raise ValueError(f"unknown occluder kind {kind!r}")


OCCLUDER_MIX = ("bench", "bench", "lamp", "lamp", "bin", "bollard", "planter", "crate", "crate")
OCCLUDER_RADIUS = {"bench": 1.1, "lamp": 0.2, "bin": 0.35, "bollard": 0.2, "planter": 1.05, "crate": 0.9, "tree": 0.3}  # largest footprints


def place_occluders(rig: Rig, keep_out: np.ndarray, seed: int) -> tuple[list[Solid], list[Obstacle]]:
    """Static occluders inside the rig's area (about one per 30 m^2) and trees just outside it.

    An occluder keeps 0.4 m clear of every point of ``keep_out`` (N x 2, e.g. all annotated
    positions), 1 m from the other occluders, and 4 m (trees: 7 m) from every camera's foot.
    """
    rng = np.random.default_rng([seed, 4])
    x0, x1, y0, y1 = rig.area
    cams = np.array([c.centre[:2] for c in rig.cameras])
    solids, obstacles = [], []
    count = max(3, round((x1 - x0) * (y1 - y0) / 30))
    kinds = [OCCLUDER_MIX[i % len(OCCLUDER_MIX)] for i in rng.permutation(count)] + ["tree"] * max(2, count // 3)
    for kind in kinds:
        outside = kind == "tree"
        for _ in range(300):
            if outside:
                side = rng.integers(4)
                t = rng.uniform(0, 1)
                d = rng.uniform(1.5, 4.0)
                xy = [np.array([x0 + t * (x1 - x0), y0 - d]), np.array([x0 + t * (x1 - x0), y1 + d]),
                      np.array([x0 - d, y0 + t * (y1 - y0)]), np.array([x1 + d, y0 + t * (y1 - y0)])][side]
            else:
                xy = np.array([rng.uniform(x0 + 0.5, x1 - 0.5), rng.uniform(y0 + 0.5, y1 - 0.5)])
            radius = OCCLUDER_RADIUS[kind]
            if np.min(np.hypot(*(cams - xy).T)) < (7.0 if outside else 4.0) + radius:
                continue
            if len(keep_out) and np.min(np.hypot(*(keep_out - xy).T)) < radius + 0.4:
                continue
            if any(math.hypot(xy[0] - o.xy[0], xy[1] - o.xy[1]) < o.radius + radius + 1.0 for o in obstacles):
                continue
            parts, radius = make_occluder(kind, xy, np.random.default_rng([seed, 5, len(obstacles)]))
            solids += parts
            obstacles.append(Obstacle((float(xy[0]), float(xy[1])), radius))
            break
    return solids, obstacles


def _noise(rng: np.random.Generator, shape: tuple[int, int], scale: float) -> np.ndarray:
    """Smooth float32 noise (std below 1) with features of about ``scale`` texels."""
    scale = max(float(scale), 1.0)
    sh, sw = int(math.ceil(shape[0] / scale)) + 2, int(math.ceil(shape[1] / scale)) + 2
    small = rng.normal(size=(sh, sw)).astype(np.float32)
    big = cv2.resize(small, (int(round(sw * scale)), int(round(sh * scale))), interpolation=cv2.INTER_CUBIC)
    return big[: shape[0], : shape[1]]


def paving_texture(width_m: float, height_m: float, texel: float, rng: np.random.Generator) -> np.ndarray:
    """RGB uint8 texture of pavers (running-bond bricks or square slabs) with grout, per-stone
    colour variation and smooth stains, ``texel`` metres per texel (no per-texel grain: it would
    make the PNGs much larger)."""
    h, w = int(round(height_m / texel)), int(round(width_m / texel))
    style = rng.integers(3)
    pw, ph = [(0.4, 0.2), (0.5, 0.5), (0.3, 0.3)][style]
    base = np.array([[0.55, 0.53, 0.50], [0.62, 0.55, 0.46], [0.55, 0.36, 0.30]])[rng.integers(3)] * rng.uniform(0.85, 1.1)
    y = (np.arange(h, dtype=np.float32) + 0.5) * texel
    x = (np.arange(w, dtype=np.float32) + 0.5) * texel
    row = np.floor(y / ph).astype(np.int64)
    shift = np.where(row % 2 == 1, pw / 2 if style == 0 else 0.0, 0.0).astype(np.float32)
    xs = x[None, :] + shift[:, None]
    col = np.floor(xs / pw).astype(np.int64)
    fx = xs / pw - col
    fy = (y / ph - row)[:, None]
    grout = np.minimum(np.minimum(fx, 1 - fx) * pw, np.minimum(fy, 1 - fy) * ph) < 0.008 + 0.5 * texel
    stone = rng.normal(0, 0.06, (int(row.max()) + 2, int(col.max()) + 2)).astype(np.float32)
    shade = 1.0 + stone[row[:, None], col] + 0.08 * _noise(rng, (h, w), 2.0 / texel) + 0.03 * _noise(rng, (h, w), 0.15 / texel)
    shade = np.where(grout, 0.6, shade)
    tex = np.clip(shade[..., None] * base[None, None].astype(np.float32), 0, 1)
    return (tex * 255).astype(np.uint8)


def asphalt_texture(size: int, texel: float, rng: np.random.Generator) -> np.ndarray:
    """A coarse far-ground texture (asphalt and grass patches), ``size`` x ``size`` texels."""
    n = _noise(rng, (size, size), 40.0 / texel)
    grass = (n > 0.3)[..., None]
    grey = np.array([0.38, 0.38, 0.37]) * (1 + 0.06 * _noise(rng, (size, size), 2.0 / texel))[..., None]
    green = np.array([0.25, 0.36, 0.17]) * (1 + 0.1 * _noise(rng, (size, size), 1.0 / texel))[..., None]
    return (np.clip(np.where(grass, green, grey), 0, 1) * 255).astype(np.uint8)


def facade_texture(width_m: float, height_m: float, rng: np.random.Generator, texel: float = 0.1) -> np.ndarray:
    """A building facade: wall colour with noise and a grid of windows, row 0 at the top."""
    h, w = max(2, int(height_m / texel)), max(2, int(width_m / texel))
    wall = np.array([[0.75, 0.72, 0.66], [0.6, 0.58, 0.55], [0.7, 0.55, 0.45], [0.82, 0.8, 0.76], [0.5, 0.45, 0.4]])[rng.integers(5)]
    tex = np.ones((h, w, 3), np.float32) * wall * (1 + 0.04 * _noise(rng, (h, w), 8.0))[..., None]
    floor_h, win_w, pitch = rng.uniform(3.0, 3.6), rng.uniform(1.0, 1.8), rng.uniform(2.5, 4.0)
    glass = np.array([0.25, 0.3, 0.38])
    y = (np.arange(h) + 0.5) * texel
    x = (np.arange(w) + 0.5) * texel
    in_row = ((height_m - y) % floor_h > 0.9) & ((height_m - y) % floor_h < 2.4) & (y < height_m - 0.6)
    in_col = ((x - 0.5 * pitch) % pitch) < win_w
    win = in_row[:, None] & in_col[None, :]
    tint = 1 + 0.15 * rng.normal(size=(int(height_m / floor_h) + 2, int(width_m / pitch) + 2))
    t = tint[((height_m - y) // floor_h).astype(int)[:, None], (x // pitch).astype(int)[None, :]]
    tex = np.where(win[..., None], glass * t[..., None], tex)
    return (np.clip(tex, 0, 1) * 255).astype(np.uint8)


def backdrop(rig: Rig, seed: int) -> list[Solid]:
    """Buildings on a rectangle around the area and the cameras, 12..20 m beyond them."""
    rng = np.random.default_rng([seed, 6])
    pts = np.vstack([np.array(rig.area).reshape(2, 2).T, np.array([c.centre[:2] for c in rig.cameras])])
    lo, hi = pts.min(0) - rng.uniform(12, 20), pts.max(0) + rng.uniform(12, 20)
    solids = []
    for axis in (0, 1):
        for edge, sign in ((lo, -1), (hi, 1)):
            t = lo[1 - axis] - 10
            while t < hi[1 - axis] + 10:
                width, depth, height = rng.uniform(8, 22), rng.uniform(8, 14), rng.uniform(7, 24)
                c = np.zeros(2)
                c[1 - axis] = t + width / 2
                c[axis] = edge[axis] + sign * depth / 2
                size = (width, depth, height) if axis == 1 else (depth, width, height)
                tex = {k: (facade_texture(size[1] if k < 2 else size[0], height, rng), 0.1) for k in range(4)}
                solids.append(box(c, 0.0, size, np.array([0.6, 0.58, 0.55]), textures=tex, shadow=False))
                t += width + rng.uniform(0, 5)
    return solids


def ground(rig: Rig, seed: int, texel: float) -> list[Solid]:
    """The paved area (the grid area plus 8 m) over a large coarse far ground (400 m square)."""
    rng = np.random.default_rng([seed, 7])
    x0, x1, y0, y1 = rig.area
    m = 8.0
    X0, X1, Y0, Y1 = x0 - m, x1 + m, y0 - m, y1 + m
    plaza = paving_texture(X1 - X0, Y1 - Y0, texel, rng)
    quad = np.array([[X0, Y0, 0.0], [X1, Y0, 0.0], [X1, Y1, 0.0], [X0, Y1, 0.0]])
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    far_texel = 0.4
    far = asphalt_texture(1000, far_texel, rng)
    R = far.shape[0] * far_texel / 2
    far_quad = np.array([[cx - R, cy - R, 0.0], [cx + R, cy - R, 0.0], [cx + R, cy + R, 0.0], [cx - R, cy + R, 0.0]])
    return [
        Solid((Face(far_quad, np.ones(3), far, far_texel, occludes=False),), shadow=False),
        Solid((Face(quad, np.ones(3), plaza, texel, occludes=False),), shadow=False),
    ]


# --------------------------------------------------------------------------------------------
# The scene


@dataclass(frozen=True)
class Lighting:
    """Sun direction (unit, towards the sun), ambient and diffuse strengths, sky colours (RGB)."""

    sun: np.ndarray
    ambient: float
    diffuse: float
    sky_top: np.ndarray
    sky_horizon: np.ndarray
    haze_distance: float  # metres at which 63% of the colour is haze


def sample_lighting(seed: int) -> Lighting:
    rng = np.random.default_rng([seed, 8])
    az, el = rng.uniform(-math.pi, math.pi), rng.uniform(math.radians(30), math.radians(65))
    sun = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    ambient = rng.uniform(0.4, 0.55)
    return Lighting(sun, ambient, 1.0 - ambient + rng.uniform(0.0, 0.15), np.array([0.35, 0.55, 0.85]) * rng.uniform(0.85, 1.05),
                    np.array([0.78, 0.83, 0.88]), rng.uniform(150, 300))


@dataclass(frozen=True)
class Scene:
    """Everything a synthetic dataset shows. ``people[k]`` is frame ``people[k].frame``."""

    rig: Rig
    seed: int
    people: list[FramePeople]
    appearance: Appearance
    solids: list[Solid]
    lighting: Lighting


def build_scene(rig: Rig, num_frames: int, seed: int, num_people: int | None = None, texel: float = 0.02) -> Scene:
    """The scene of ``rig``: real Wildtrack people or ``num_people`` simulated walkers, occluders,
    ground (paving ``texel`` metres per texel), backdrop and lighting, all from ``seed``."""
    if num_frames < 1:
        raise ValueError(f"frames must be >= 1, got {num_frames}")
    grid = rig.layout.grid
    if rig.name == "wildtrack":
        rows = wildtrack_rows()
        people = wildtrack_people(rows, grid, num_frames, seed)
        solids, _ = place_occluders(rig, grid.world_from_position_id(rows[:, 2]), seed)
        ids = np.unique(np.concatenate([p.person_id for p in people]))
        appearance = sample_appearance(ids, seed)
    else:
        P = rig.default_people if num_people is None else num_people
        if P < 1:
            raise ValueError(f"num_people must be >= 1, got {P}")
        solids, obstacles = place_occluders(rig, np.zeros((0, 2)), seed)
        appearance = sample_appearance(np.arange(P), seed)
        people = snap_people(grid, simulate_walkers(rig.area, obstacles, P, num_frames, seed))
    solids = ground(rig, seed, texel) + solids + backdrop(rig, seed)
    return Scene(rig, seed, people, appearance, solids, sample_lighting(seed))
