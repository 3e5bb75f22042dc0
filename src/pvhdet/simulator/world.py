"""The static world around the people: occluders, ground, backdrop of buildings and lighting.

- Occluders (:func:`place_occluders`): benches, lamp posts, bins, planters, crates, bollards
  inside the rig's area and trees just outside it, placed where no person stands and away
  from the cameras.
- Ground (:func:`ground`): a textured paved area over a large coarse far ground.
- Backdrop (:func:`backdrop`): buildings with windowed facades around the area and the cameras.
- Lighting (:func:`sample_lighting`): sun, ambient, sky colours and haze.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pvhdet.simulator.people import Obstacle
from pvhdet.simulator.rigs import Rig
from pvhdet.simulator.solids import Face, Solid, blob, box, prism
from pvhdet.simulator.textures import asphalt_texture, facade_texture, paving_texture

# --------------------------------------------------------------------------------------------
# Occluders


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
                xy = [
                    np.array([x0 + t * (x1 - x0), y0 - d]),
                    np.array([x0 + t * (x1 - x0), y1 + d]),
                    np.array([x0 - d, y0 + t * (y1 - y0)]),
                    np.array([x1 + d, y0 + t * (y1 - y0)]),
                ][side]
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


# --------------------------------------------------------------------------------------------
# Backdrop and ground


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
# Lighting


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
    """The scene's lighting, drawn from ``seed``: the sun 30..65 degrees high in any direction."""
    rng = np.random.default_rng([seed, 8])
    az, el = rng.uniform(-math.pi, math.pi), rng.uniform(math.radians(30), math.radians(65))
    sun = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    ambient = rng.uniform(0.4, 0.55)
    return Lighting(
        sun,
        ambient,
        1.0 - ambient + rng.uniform(0.0, 0.15),
        np.array([0.35, 0.55, 0.85]) * rng.uniform(0.85, 1.05),
        np.array([0.78, 0.83, 0.88]),
        rng.uniform(150, 300),
    )
