"""The static world around the people: occluders, ground, backdrop of buildings and lighting.

- Occluders (:func:`place_occluders`): benches, lamp posts, bins, planters, crates, bollards
  inside the rig's area and trees just outside it, placed where no person stands and away
  from the cameras; ``scene_objects`` adds street lamps, trees, conifers, signs, parasols,
  columns and hedges inside and parked cars, lamps, trees and signs around the area.
- Seats (:func:`seat`): the bench a sitting person sits on (``people_postures``).
- Ground (:func:`ground`): a textured paved area over a large coarse far ground.
- Backdrop (:func:`backdrop`): buildings with windowed facades around the area and the cameras;
  ``scene_buildings`` puts nearer, taller, varied ones (gabled houses, towers) that cast shadows.
- Lighting (:func:`sample_lighting`): sun, ambient, sky colours and haze.

Each ``scene_*`` switch draws from its own stream; ``scene_textures`` gives the ground and the
facades the ``random_*`` textures (with it, the base backdrop's buildings are drawn without the
base facades' draws between them, so they are placed differently).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from pvhdet.simulator.people import Obstacle
from pvhdet.simulator.randomization import NO_RANDOMIZATION, DomainRandomization, stream
from pvhdet.simulator.rigs import Rig
from pvhdet.simulator.solids import Face, Solid, blob, box, convex_solid, prism
from pvhdet.simulator.textures import (
    FACADE_TEXEL,
    asphalt_texture,
    facade_texture,
    paving_texture,
    random_facade_texture,
    random_far_texture,
    random_ground_texture,
)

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
    if kind == "street_lamp":
        h, arm = rng.uniform(5.0, 8.0), rng.uniform(0.8, 1.6)
        grey = np.array([0.3, 0.31, 0.33]) * rng.uniform(0.5, 1.4)
        pole = prism(xy, 0.09, 0.0, h, grey, sides=8, top_radius=0.06)
        bracket = box(xy + arm / 2 * along, yaw, (arm, 0.08, 0.08), grey, z0=h - 0.1)
        return [pole, bracket, box(xy + arm * along, yaw, (0.5, 0.25, 0.15), grey * 0.8, z0=h - 0.25)], 0.25
    if kind == "sign":
        h, w = rng.uniform(2.2, 2.8), rng.uniform(0.45, 0.8)
        panel = np.array([[0.75, 0.1, 0.1], [0.1, 0.25, 0.65], [0.9, 0.9, 0.88], [0.9, 0.75, 0.1], [0.1, 0.45, 0.2]])[rng.integers(5)]
        return [
            prism(xy, 0.04, 0.0, h, np.array([0.5, 0.5, 0.52]), sides=6),
            box(xy, yaw, (0.04, w, w * rng.uniform(0.7, 1.2)), panel, z0=h - w),
        ], 0.2
    if kind == "car":
        L, W = rng.uniform(3.8, 4.9), rng.uniform(1.65, 1.9)
        paint = _car_colour(rng)
        wheels = box(xy, yaw, (L - 0.5, W - 0.1, 0.35), np.array([0.06, 0.06, 0.06]))
        cabin = (L * rng.uniform(0.45, 0.6), W * 0.88, rng.uniform(0.45, 0.6))
        return [wheels, box(xy, yaw, (L, W, 0.6), paint, z0=0.3), box(xy - rng.uniform(0.0, 0.4) * along, yaw, cabin, paint * 0.55, z0=0.9)], L / 2
    if kind == "parasol":
        r, h = rng.uniform(1.1, 1.7), rng.uniform(2.2, 2.5)
        cloth = np.array([[0.92, 0.9, 0.85], [0.8, 0.72, 0.55], [0.7, 0.15, 0.12], [0.2, 0.35, 0.25]])[rng.integers(4)]
        return [prism(xy, 0.03, 0.0, h, np.array([0.3, 0.3, 0.3]), sides=6), prism(xy, r, h - 0.05, h + 0.45, cloth, sides=8, top_radius=0.08)], 0.5
    if kind == "column":
        h = rng.uniform(3.5, 6.0)
        stone = np.array([0.8, 0.8, 0.78]) * rng.uniform(0.7, 1.1)
        shaft = prism(xy, 0.28, 1.0, h, stone, sides=12, top_radius=0.22)
        return [box(xy, yaw, (0.9, 0.9, 1.0), stone), shaft, box(xy, yaw, (1.0, 1.0, 1.0), stone, z0=h)], 0.65
    if kind == "big_tree":
        h = rng.uniform(2.6, 4.0)
        trunk = prism(xy, rng.uniform(0.15, 0.28), 0.0, h + 1.0, np.array([0.3, 0.22, 0.15]) * rng.uniform(0.6, 1.2), sides=8, top_radius=0.12)
        r = rng.uniform(2.0, 3.5)
        leaves = np.array([0.16, 0.32, 0.12]) * rng.uniform(0.6, 1.4) + rng.normal(0, 0.02, 3)
        return [trunk, blob([xy[0], xy[1], h + r * 0.85], [r, r, r * rng.uniform(0.8, 1.2)], np.clip(leaves, 0, 1), rng, points=80)], 0.4
    if kind == "conifer":
        r, h = rng.uniform(0.7, 1.2), rng.uniform(5.0, 9.0)
        leaves = np.array([0.12, 0.25, 0.12]) * rng.uniform(0.7, 1.5)
        return [
            prism(xy, 0.15, 0.0, 1.2, np.array([0.3, 0.22, 0.15]), sides=8),
            blob([xy[0], xy[1], 1.0 + h / 2], [r, r, h / 2], leaves, rng, points=50),
        ], r
    if kind == "hedge":
        L = rng.uniform(2.0, 5.0)
        green = np.array([0.16, 0.3, 0.12]) * rng.uniform(0.7, 1.3)
        return [box(xy, yaw, (L, rng.uniform(0.6, 1.0), rng.uniform(0.8, 1.5)), green)], L / 2
    raise ValueError(f"unknown occluder kind {kind!r}")


def _car_colour(rng: np.random.Generator) -> np.ndarray:
    """A car's paint: mostly white, black, grey or silver, sometimes a colour."""
    if rng.random() < 0.7:
        return np.full(3, rng.choice([0.08, 0.3, 0.55, 0.75, 0.92])) * rng.uniform(0.9, 1.1)
    return np.clip(rng.uniform(0.05, 0.9, 3), 0, 1)


OCCLUDER_MIX = ("bench", "bench", "lamp", "lamp", "bin", "bollard", "planter", "crate", "crate")
OCCLUDER_RADIUS = {  # largest footprints
    "bench": 1.1, "lamp": 0.2, "bin": 0.35, "bollard": 0.2, "planter": 1.05, "crate": 0.9, "tree": 0.3,
    "street_lamp": 0.25, "sign": 0.2, "car": 2.45, "parasol": 0.5, "column": 0.65, "big_tree": 0.4, "conifer": 1.2, "hedge": 2.5,
}  # fmt: skip
# scene_objects: the extra occluders inside the area (one per INSIDE_AREA m^2) and around it (one per AROUND_LENGTH m of its border)
INSIDE_MIX = ("street_lamp", "big_tree", "conifer", "sign", "parasol", "parasol", "column", "hedge", "bench", "bin", "planter")
AROUND_MIX = ("car", "car", "car", "street_lamp", "street_lamp", "tree", "big_tree", "conifer", "sign", "hedge")
INSIDE_AREA, AROUND_LENGTH = 45.0, 5.0
AROUND_DISTANCE = (0.5, 6.0)  # metres outside the area's border
TREE_DISTANCE = (1.5, 4.0)  # the base trees'


def _border_point(rng: np.random.Generator, area, distance: tuple[float, float]) -> np.ndarray:
    """A point ``distance`` (uniform) outside a random side of ``area``, uniform along it."""
    x0, x1, y0, y1 = area
    side = rng.integers(4)
    t = rng.uniform(0, 1)
    d = rng.uniform(*distance)
    return [
        np.array([x0 + t * (x1 - x0), y0 - d]),
        np.array([x0 + t * (x1 - x0), y1 + d]),
        np.array([x0 - d, y0 + t * (y1 - y0)]),
        np.array([x1 + d, y0 + t * (y1 - y0)]),
    ][side]


def _place(
    kind: str, rng: np.random.Generator, make_rng, rig: Rig, keep_out: np.ndarray, obstacles: list[Obstacle], outside: tuple[float, float] | None
) -> list[Solid]:
    """Place one occluder of ``kind`` inside the area, or ``outside`` (distance range) it: up to 300
    tries drawn from ``rng`` for a spot clear of ``keep_out``, ``obstacles`` and the cameras (see
    :func:`place_occluders`); its solids are drawn from ``make_rng()`` and its obstacle appended.
    Returns its solids ([] when no spot was found)."""
    x0, x1, y0, y1 = rig.area
    cams = np.array([c.centre[:2] for c in rig.cameras])
    for _ in range(300):
        if outside:
            xy = _border_point(rng, rig.area, outside)
        else:
            xy = np.array([rng.uniform(x0 + 0.5, x1 - 0.5), rng.uniform(y0 + 0.5, y1 - 0.5)])
        radius = OCCLUDER_RADIUS[kind]
        if np.min(np.hypot(*(cams - xy).T)) < (7.0 if outside else 4.0) + radius:
            continue
        if len(keep_out) and np.min(np.hypot(*(keep_out - xy).T)) < radius + 0.4:
            continue
        if any(math.hypot(xy[0] - o.xy[0], xy[1] - o.xy[1]) < o.radius + radius + 1.0 for o in obstacles):
            continue
        parts, radius = make_occluder(kind, xy, make_rng())
        obstacles.append(Obstacle((float(xy[0]), float(xy[1])), radius))
        return parts
    return []


def place_occluders(rig: Rig, keep_out: np.ndarray, seed: int, more: bool = False) -> tuple[list[Solid], list[Obstacle]]:
    """Static occluders inside the rig's area (about one per 30 m^2) and trees just outside it;
    ``more`` (domain randomization ``scene_objects``): also ``INSIDE_MIX`` inside the area and
    ``AROUND_MIX`` around it, from their own stream.

    An occluder keeps 0.4 m clear of every point of ``keep_out`` (N x 2, e.g. all annotated
    positions), 1 m from the other occluders, and 4 m (outside the area: 7 m) from every camera's foot.
    """
    rng = np.random.default_rng([seed, 4])
    x0, x1, y0, y1 = rig.area
    solids, obstacles = [], []
    count = max(3, round((x1 - x0) * (y1 - y0) / 30))
    kinds = [OCCLUDER_MIX[i % len(OCCLUDER_MIX)] for i in rng.permutation(count)] + ["tree"] * max(2, count // 3)
    for kind in kinds:
        solids += _place(
            kind, rng, lambda: np.random.default_rng([seed, 5, len(obstacles)]), rig, keep_out, obstacles, TREE_DISTANCE if kind == "tree" else None
        )
    if more:
        r = stream(seed, "scene_objects")
        inside = [INSIDE_MIX[i % len(INSIDE_MIX)] for i in r.permutation(max(2, round((x1 - x0) * (y1 - y0) / INSIDE_AREA)))]
        around = [AROUND_MIX[i % len(AROUND_MIX)] for i in r.permutation(max(4, round(2 * (x1 - x0 + y1 - y0) / AROUND_LENGTH)))]
        for kind, zone in [(k, None) for k in inside] + [(k, AROUND_DISTANCE) for k in around]:
            solids += _place(kind, r, lambda: stream(seed, "scene_objects", len(obstacles)), rig, keep_out, obstacles, zone)
    return solids, obstacles


SEAT_LENGTH = (1.2, 1.9)  # metres, across the sitter
SEAT_DEPTH = 0.45
SEAT_BACK = 0.08  # the seat's centre behind the sitter's position (metres), so the thighs overhang its front
BACKREST = (0.33, 0.45)  # behind the position, and height (metres)


def seat(xy: np.ndarray, yaw: float, top: float, rng: np.random.Generator) -> list[Solid]:
    """The bench a person at ``xy`` facing ``yaw`` sits on, its seat ``top`` metres high."""
    fwd, left = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    wood = np.array([0.45, 0.30, 0.18]) * rng.uniform(0.6, 1.3)
    metal = np.array([0.18, 0.2, 0.22]) * rng.uniform(0.7, 1.5)
    L = rng.uniform(*SEAT_LENGTH)
    centre = xy - SEAT_BACK * fwd
    back, back_h = BACKREST
    solids = [box(centre, yaw, (SEAT_DEPTH, L, 0.06), wood, z0=top - 0.06), box(xy - back * fwd, yaw, (0.05, L, back_h), wood, z0=top + 0.05)]
    return solids + [box(centre + k * (L / 2 - 0.1) * left, yaw, (SEAT_DEPTH, 0.06, top - 0.06), metal) for k in (-1, 1)]


# --------------------------------------------------------------------------------------------
# Backdrop and ground


def backdrop(rig: Rig, seed: int, textures: bool = False) -> list[Solid]:
    """Buildings on a rectangle around the area and the cameras, 12..20 m beyond them; their
    facades are ``random_facade_texture`` ones from the ``scene_textures`` stream if ``textures``."""
    rng = np.random.default_rng([seed, 6])
    facades = stream(seed, "scene_textures", 1) if textures else None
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
                tex = _facades(size, facades if textures else rng, textures)
                solids.append(box(c, 0.0, size, np.array([0.6, 0.58, 0.55]), textures=tex, shadow=False))
                t += width + rng.uniform(0, 5)
    return solids


def _facades(size, rng: np.random.Generator, random: bool) -> dict[int, tuple[np.ndarray, float]]:
    """The four wall textures of a box building of ``size`` (x, y, height): base or random facades."""
    width = lambda k: size[1] if k < 2 else size[0]
    if random:
        return {k: (random_facade_texture(width(k), size[2], rng), FACADE_TEXEL) for k in range(4)}
    return {k: (facade_texture(width(k), size[2], rng), 0.1) for k in range(4)}


# scene_buildings: buildings on a rectangle BUILDING_MARGIN beyond the area and the cameras
BUILDING_MARGIN = (3.0, 25.0)  # metres, per side
GAP_SHARE = 0.25  # of the building plots are left open (sky and far ground show through)
BUILDING_WIDTH, BUILDING_DEPTH, BUILDING_HEIGHT = (6.0, 24.0), (8.0, 16.0), (5.0, 28.0)
TOWER_SHARE, TOWER_HEIGHT = 0.1, (30.0, 50.0)
GABLE_SHARE, GABLE_HEIGHT = 0.4, (2.0, 5.0)
SETBACK = (0.0, 5.0)  # a building's front behind the rectangle, metres
_ROOFS = np.array([[0.45, 0.2, 0.15], [0.3, 0.3, 0.32], [0.35, 0.25, 0.2], [0.2, 0.22, 0.25]])


def random_buildings(rig: Rig, seed: int, textures: bool) -> list[Solid]:
    """scene_buildings: rows of buildings of varied size (some towers, some gabled houses) close
    around the area and the cameras, casting shadows; facades as in :func:`backdrop`."""
    rng = stream(seed, "scene_buildings")
    facades = stream(seed, "scene_textures", 2) if textures else rng
    pts = np.vstack([np.array(rig.area).reshape(2, 2).T, np.array([c.centre[:2] for c in rig.cameras])])
    lo, hi = pts.min(0) - rng.uniform(*BUILDING_MARGIN, 2), pts.max(0) + rng.uniform(*BUILDING_MARGIN, 2)
    solids = []
    for axis in (0, 1):
        for edge, sign in ((lo, -1), (hi, 1)):
            t = lo[1 - axis] - 15
            while t < hi[1 - axis] + 15:
                width, depth = rng.uniform(*BUILDING_WIDTH), rng.uniform(*BUILDING_DEPTH)
                height = rng.uniform(*TOWER_HEIGHT) if rng.random() < TOWER_SHARE else rng.uniform(*BUILDING_HEIGHT)
                c = np.zeros(2)
                c[1 - axis] = t + width / 2
                c[axis] = edge[axis] + sign * (depth / 2 + rng.uniform(*SETBACK))
                size = (width, depth, height) if axis == 1 else (depth, width, height)
                wall = np.clip(rng.uniform(0.85, 1.1) + rng.normal(0, 0.03, 3), 0, 1.2)
                t += width + rng.uniform(0, 4)
                if rng.random() < GAP_SHARE:
                    continue
                solids.append(box(c, 0.0, size, wall, textures=_facades(size, facades, textures)))
                if height < 15 and rng.random() < GABLE_SHARE:
                    solids.append(_gable(c, size, rng.uniform(*GABLE_HEIGHT), _ROOFS[rng.integers(len(_ROOFS))] * rng.uniform(0.8, 1.2)))
    return solids


def _gable(centre: np.ndarray, size, rise: float, colour: np.ndarray) -> Solid:
    """A gable roof on a box building of ``size`` at ``centre``: its ridge along the longer side, ``rise`` metres high."""
    lx, ly, h = size
    ridge = np.array([1.0, 0.0]) if lx >= ly else np.array([0.0, 1.0])
    half = np.array([lx, ly]) / 2
    eaves = [np.array([centre[0] + sx * half[0], centre[1] + sy * half[1], h]) for sx in (-1, 1) for sy in (-1, 1)]
    ends = [np.array([*(centre + s * ridge * half), h + rise]) for s in (-1, 1)]
    return convex_solid(np.array(eaves + ends), colour)


def ground(rig: Rig, seed: int, texel: float, textures: bool = False) -> list[Solid]:
    """The paved area (the grid area plus 8 m) over a large coarse far ground (400 m square);
    ``textures`` (``scene_textures``): ``random_ground_texture`` and ``random_far_texture`` ones."""
    rng = np.random.default_rng([seed, 7]) if not textures else stream(seed, "scene_textures")
    x0, x1, y0, y1 = rig.area
    m = 8.0
    X0, X1, Y0, Y1 = x0 - m, x1 + m, y0 - m, y1 + m
    plaza = (random_ground_texture if textures else paving_texture)(X1 - X0, Y1 - Y0, texel, rng)
    quad = np.array([[X0, Y0, 0.0], [X1, Y0, 0.0], [X1, Y1, 0.0], [X0, Y1, 0.0]])
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    far_texel = 0.4
    far = (random_far_texture if textures else asphalt_texture)(1000, far_texel, rng)
    R = far.shape[0] * far_texel / 2
    far_quad = np.array([[cx - R, cy - R, 0.0], [cx + R, cy - R, 0.0], [cx + R, cy + R, 0.0], [cx - R, cy + R, 0.0]])
    return [
        Solid((Face(far_quad, np.ones(3), far, far_texel, occludes=False),), shadow=False),
        Solid((Face(quad, np.ones(3), plaza, texel, occludes=False),), shadow=False),
    ]


# --------------------------------------------------------------------------------------------
# Lighting


WHITE = np.ones(3)
SHADOW_DARKNESS = 0.9  # the share of the sun's light a shadow takes away
SKY_HEIGHT, SKY_CURVE = 0.45, 0.7  # the sky reaches its zenith colour at this ray elevation (sine), along this power


@dataclass(frozen=True)
class Lighting:
    """Sun direction (unit, towards the sun), ambient and diffuse strengths, sky colours (RGB),
    the colours of the sun's and the sky's light, shadow darkness and sky gradient."""

    sun: np.ndarray
    ambient: float
    diffuse: float
    sky_top: np.ndarray
    sky_horizon: np.ndarray
    haze_distance: float  # metres at which 63% of the colour is haze
    sun_colour: np.ndarray = field(default_factory=lambda: WHITE.copy())  # RGB factors of the direct light
    sky_light: np.ndarray = field(default_factory=lambda: WHITE.copy())  # RGB factors of the ambient light
    shadow_darkness: float = SHADOW_DARKNESS
    sky_height: float = SKY_HEIGHT
    sky_curve: float = SKY_CURVE

    def light(self, direct: np.ndarray | float) -> np.ndarray:
        """RGB light (... x 3) on a surface that receives ``direct`` (...) of the sun: the ambient
        sky light plus the direct light, in their colours."""
        return self.ambient * self.sky_light + np.asarray(direct)[..., None] * self.sun_colour


# light_sun, light_sky, light_shadows: the ranges randomization draws from (uniform)
SUN_ELEVATION = (15.0, 75.0)  # degrees
AMBIENT = (0.35, 0.6)
SUN_WARMTH = (0.0, 1.0)  # 0 white .. 1 warm (the green and blue of the sun's light times 0.92, 0.8)
SKY_BLUENESS = (0.0, 1.0)  # 0 white .. 1 bluish (the sky's light red, green, blue times 0.9, 0.97, 1.1)
SKY_TOPS = np.array([[0.16, 0.36, 0.82], [0.3, 0.52, 0.9], [0.5, 0.68, 0.92], [0.72, 0.75, 0.8]])  # deep blue .. overcast
SKY_HEIGHTS, SKY_CURVES = (0.2, 0.7), (0.4, 1.3)
HAZE_DISTANCE = (100.0, 600.0)
SHADOW_DARKNESSES = (0.55, 0.95)


def sample_lighting(seed: int, randomize: DomainRandomization = NO_RANDOMIZATION) -> Lighting:
    """The scene's lighting, drawn from ``seed``: the sun 30..65 degrees high in any direction;
    the ``light_sun``, ``light_sky`` and ``light_shadows`` switches of ``randomize`` redraw the sun,
    the sky and the shadows' darkness from their own streams."""
    rng = np.random.default_rng([seed, 8])
    az, el = rng.uniform(-math.pi, math.pi), rng.uniform(math.radians(30), math.radians(65))
    sun = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    ambient = rng.uniform(0.4, 0.55)
    light = Lighting(
        sun,
        ambient,
        1.0 - ambient + rng.uniform(0.0, 0.15),
        np.array([0.35, 0.55, 0.85]) * rng.uniform(0.85, 1.05),
        np.array([0.78, 0.83, 0.88]),
        rng.uniform(150, 300),
    )
    changes = {}
    if randomize.light_sun:
        r = stream(seed, "light_sun")
        az, el = r.uniform(-math.pi, math.pi), math.radians(r.uniform(*SUN_ELEVATION))
        ambient, warm, blue = r.uniform(*AMBIENT), r.uniform(*SUN_WARMTH), r.uniform(*SKY_BLUENESS)
        changes.update(
            sun=np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]),
            ambient=ambient,
            diffuse=1.0 - ambient + r.uniform(0.0, 0.3),
            sun_colour=np.array([1.0, 1.0 - 0.08 * warm, 1.0 - 0.2 * warm]),
            sky_light=np.array([1.0 - 0.1 * blue, 1.0 - 0.03 * blue, 1.0 + 0.1 * blue]),
        )
    if randomize.light_sky:
        r = stream(seed, "light_sky")
        t = r.uniform(0, len(SKY_TOPS) - 1)
        i = min(int(t), len(SKY_TOPS) - 2)
        top = SKY_TOPS[i] + (t - i) * (SKY_TOPS[i + 1] - SKY_TOPS[i])
        changes.update(
            sky_top=top * r.uniform(0.85, 1.1),
            sky_horizon=np.clip(r.uniform(0.72, 0.95) + r.normal(0, 0.03, 3), 0, 1),
            haze_distance=r.uniform(*HAZE_DISTANCE),
            sky_height=r.uniform(*SKY_HEIGHTS),
            sky_curve=r.uniform(*SKY_CURVES),
        )
    if randomize.light_shadows:
        changes.update(shadow_darkness=stream(seed, "light_shadows").uniform(*SHADOW_DARKNESSES))
    return replace(light, **changes)
