"""The people of a synthetic dataset: their looks, and where they stand and walk in every frame.

- Appearance (:func:`sample_appearance`): height, build, clothing colours, patterns and flags
  (jacket, skirt, backpack, ...) and gait style of each person id, fixed over frames; the
  ``people_*`` switches of :class:`~pvhdet.simulator.randomization.DomainRandomization` widen
  them (each from its own random stream).
- ``wildtrack`` places the real annotated people of each of the 400 annotated frames
  (``resources/wildtrack/positions.csv``, :func:`wildtrack_people`); the other rigs simulate
  walkers on smooth, collision-avoiding paths (goal seeking + social repulsion,
  :func:`simulate_walkers`). Positions are snapped to the rig's 2.5 cm positionID grid, so
  annotated positions are exact. Heading and gait phase follow each person's motion; slow
  people stand. With ``people_postures``, some people of the simulated rigs stand still or sit
  on a bench all through the sequence (:func:`place_stationary`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.geometry import WorldGrid
from pvhdet.resources import resource_path
from pvhdet.simulator.patterns import PLAIN, sample_pattern
from pvhdet.simulator.randomization import NO_RANDOMIZATION, DomainRandomization, stream
from pvhdet.simulator.rigs import FRAME_DT

SLOTS = ("skin", "hair", "shirt", "shirt2", "trousers", "shoes", "bag", "hat")
# The base renderer's flags, then those only domain randomization sets.
FLAGS = ("stripes", "jacket", "backpack", "long_hair", "hat", "short_sleeves", "shorts", "skirt", "handbag", "shoulder_bag", "bald")

_SKIN = np.array([[0.96, 0.80, 0.69], [0.90, 0.72, 0.58], [0.80, 0.60, 0.45], [0.63, 0.45, 0.32], [0.45, 0.31, 0.22], [0.33, 0.22, 0.15]])
_HAIR = np.array([[0.08, 0.07, 0.06], [0.22, 0.14, 0.08], [0.38, 0.25, 0.14], [0.75, 0.62, 0.38], [0.60, 0.60, 0.58], [0.50, 0.22, 0.10]])
_TROUSERS = np.array(
    [[0.20, 0.27, 0.42], [0.13, 0.18, 0.30], [0.10, 0.10, 0.12], [0.40, 0.40, 0.42], [0.70, 0.63, 0.48], [0.35, 0.25, 0.18], [0.35, 0.36, 0.22]]
)
_SHOES = np.array([[0.08, 0.08, 0.08], [0.85, 0.85, 0.85], [0.30, 0.20, 0.12], [0.20, 0.20, 0.25]])
_FLAG_P = {"stripes": 0.2, "jacket": 0.2, "backpack": 0.2, "long_hair": 0.25, "hat": 0.1, "short_sleeves": 0.35, "shorts": 0.1, "skirt": 0.08}

# people_shape: heights and builds
CHILD_SHARE = 0.08  # of the people are children ...
CHILD_HEIGHT = (1.1, 1.45)  # ... this tall (uniform, metres)
ADULT_HEIGHT = (1.72, 0.1, 1.5, 2.05)  # mean, std, min, max (metres)
BUILD = (1.0, 0.1, 0.8, 1.3)  # width factor: mean, std, min, max
# people_colours
GREY_HAIR_SHARE, DYED_HAIR_SHARE, BALD_SHARE = 0.15, 0.06, 0.06
NEUTRAL_SHARE = 0.3  # clothing colours that are greys, blacks and whites
JEANS_SHARE = 0.5  # trousers in denim blues
_DENIM = np.array([[0.12, 0.16, 0.28], [0.22, 0.3, 0.48], [0.38, 0.48, 0.66], [0.55, 0.62, 0.75]])
# people_accessories: the chance of each
ACCESSORY_P = {"backpack": 0.3, "handbag": 0.15, "shoulder_bag": 0.15, "hat": 0.15}
# people_gait
STRIDE_SCALE = (0.8, 1.25)  # metres per gait cycle, times STRIDE_CYCLE
ARM_SWING_SCALE = (0.4, 1.5)  # arm swing, times body.ARM_SWING


@dataclass(frozen=True)
class Appearance:
    """Looks and gait style of P people (rows). Colours are RGB in [0, 1]; heights in metres.

    ``pattern`` (a :data:`~pvhdet.simulator.patterns.PATTERNS` index, 0 plain), its second
    colour and its scale (metres) are per person and clothing slot. The gait style turns the
    walked gait phase ``phase`` into ``phase / stride + phase_offset`` and scales the arm swing.
    """

    person_id: np.ndarray  # P
    height: np.ndarray  # P, 1.5 .. 1.95 (people_shape: 1.1 .. 2.05)
    build: np.ndarray  # P, width factor ~0.9 .. 1.15 (people_shape: 0.8 .. 1.3)
    colour: np.ndarray  # P x len(SLOTS) x 3
    flag: np.ndarray  # P x len(FLAGS) bool
    pattern: np.ndarray  # P x len(SLOTS) int
    pattern_colour: np.ndarray  # P x len(SLOTS) x 3
    pattern_scale: np.ndarray  # P x len(SLOTS) metres
    stride: np.ndarray  # P, gait cycle length factor
    phase_offset: np.ndarray  # P radians
    arm_swing: np.ndarray  # P, arm swing factor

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


def _any_colour(rng: np.random.Generator) -> np.ndarray:
    """A clothing colour of the whole range: ``NEUTRAL_SHARE`` greys, the rest any hue, saturation and value."""
    if rng.random() < NEUTRAL_SHARE:
        return np.clip(rng.uniform(0.04, 0.97) + rng.normal(0, 0.015, 3), 0, 1)
    hsv = np.uint8([[[rng.uniform(0, 180), rng.uniform(0.1, 1.0) * 255, rng.uniform(0.15, 1.0) * 255]]])
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float64) / 255.0


def _blend(rng: np.random.Generator, palette: np.ndarray, sigma: float) -> np.ndarray:
    """A colour between two neighbouring rows of ``palette`` (a continuous range), jittered."""
    t = rng.uniform(0, len(palette) - 1)
    i = min(int(t), len(palette) - 2)
    return np.clip(palette[i] + (t - i) * (palette[i + 1] - palette[i]) + rng.normal(0, sigma, 3), 0, 1)


def sample_appearance(person_ids: np.ndarray, seed: int, randomize: DomainRandomization = NO_RANDOMIZATION) -> Appearance:
    """Looks of each person id, drawn from an RNG of ``(seed, id)`` (independent of the others);
    each ``people_*`` switch of ``randomize`` redraws its part from its own stream of ``(seed, id)``."""
    P = len(person_ids)
    height, build = np.zeros(P), np.zeros(P)
    colour = np.zeros((P, len(SLOTS), 3))
    flag = np.zeros((P, len(FLAGS)), bool)
    pattern, pattern_colour, pattern_scale = np.full((P, len(SLOTS)), PLAIN), np.zeros((P, len(SLOTS), 3)), np.ones((P, len(SLOTS)))
    stride, phase_offset, arm_swing = np.ones(P), np.zeros(P), np.ones(P)
    for n, pid in enumerate(person_ids):
        rng = np.random.default_rng([seed, 1, int(pid)])
        height[n] = np.clip(rng.normal(1.73, 0.09), 1.5, 1.95)
        build[n] = np.clip(rng.normal(1.0, 0.06), 0.88, 1.15)
        flags = {k: rng.random() < p for k, p in _FLAG_P.items()}
        flags["shorts"] &= not flags["skirt"]
        flag[n] = [flags.get(k, False) for k in FLAGS]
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
        if randomize.people_shape:
            r = stream(seed, "people_shape", pid)
            mean, std, lo, hi = ADULT_HEIGHT
            height[n] = r.uniform(*CHILD_HEIGHT) if r.random() < CHILD_SHARE else np.clip(r.normal(mean, std), lo, hi)
            mean, std, lo, hi = BUILD
            build[n] = np.clip(r.normal(mean, std), lo, hi)
        if randomize.people_colours:
            colour[n], flag[n, FLAGS.index("bald")] = _varied_colours(stream(seed, "people_colours", pid))
        if randomize.people_accessories:
            r = stream(seed, "people_accessories", pid)
            for k, p in ACCESSORY_P.items():
                flag[n, FLAGS.index(k)] |= r.random() < p
        if randomize.people_patterns:
            r = stream(seed, "people_patterns", pid)
            for s, slot in enumerate(SLOTS):
                pattern[n, s], pattern_colour[n, s], pattern_scale[n, s] = sample_pattern(r, slot, colour[n, s])
        if randomize.people_gait:
            r = stream(seed, "people_gait", pid)
            stride[n], phase_offset[n], arm_swing[n] = r.uniform(*STRIDE_SCALE), r.uniform(0, 2 * math.pi), r.uniform(*ARM_SWING_SCALE)
    return Appearance(
        np.asarray(person_ids, np.int64), height, build, colour, flag, pattern, pattern_colour, pattern_scale, stride, phase_offset, arm_swing
    )


def _varied_colours(rng: np.random.Generator) -> tuple[np.ndarray, bool]:
    """people_colours: the colour of every slot (len(SLOTS) x 3) and whether the person is bald."""
    skin = _blend(rng, _SKIN, 0.025)
    u = rng.random()
    if u < GREY_HAIR_SHARE:
        hair = np.clip(rng.uniform(0.35, 0.9) + rng.normal(0, 0.02, 3), 0, 1)
    elif u < GREY_HAIR_SHARE + DYED_HAIR_SHARE:
        hair = _hsv_colour(rng)
    else:
        hair = _blend(rng, _HAIR, 0.03)
    shirt = _any_colour(rng)
    shirt2 = np.clip(1.0 - shirt + rng.normal(0, 0.1, 3), 0, 1) if rng.random() < 0.3 else _any_colour(rng)
    trousers = _blend(rng, _DENIM, 0.03) if rng.random() < JEANS_SHARE else _any_colour(rng) * rng.uniform(0.5, 1.0)
    shoes, bag, hat = _any_colour(rng), _any_colour(rng) * 0.7, _any_colour(rng)
    return np.stack([skin, hair, shirt, shirt2, trousers, shoes, bag, hat]), bool(rng.random() < BALD_SHARE)


@dataclass(frozen=True)
class FramePeople:
    """The people of one frame: ground position on the grid, heading, gait phase and amplitude,
    and who sits (None: nobody)."""

    frame: int
    person_id: np.ndarray  # N
    xy: np.ndarray  # N x 2 metres, on grid nodes
    yaw: np.ndarray  # N radians, heading direction in the ground plane
    phase: np.ndarray  # N radians, gait cycle
    gait: np.ndarray  # N in [0, 1]: 0 standing, 1 full stride
    sitting: np.ndarray | None = None  # N bool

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
    return [FramePeople(p.frame, p.person_id, snap_to_grid(grid, p.xy), p.yaw, p.phase, p.gait, p.sitting) for p in people]


# people_postures: the share of a simulated rig's people that stand still or sit all through
STANDING_SHARE, SITTING_SHARE = 0.1, 0.08
STANDING_GAIT = 0.12  # a standing person's stance (gait amplitude at a fixed phase)
STANDING_RADIUS, SITTING_RADIUS = 0.45, 1.0  # their footprints for the walkers (a sitter's bench included)


@dataclass(frozen=True)
class Stationary:
    """People who stay put: positions N x 2, headings N, stance phases N, sitting N bool."""

    xy: np.ndarray
    yaw: np.ndarray
    phase: np.ndarray
    sitting: np.ndarray

    def obstacles(self) -> list[Obstacle]:
        return [Obstacle((float(x), float(y)), SITTING_RADIUS if s else STANDING_RADIUS) for (x, y), s in zip(self.xy, self.sitting)]


def place_stationary(area, obstacles: list[Obstacle], num_people: int, seed: int) -> Stationary:
    """people_postures: how many of ``num_people`` stand still (``STANDING_SHARE``) or sit
    (``SITTING_SHARE``), and where: free points of ``area`` 1.5 m apart, clear of ``obstacles``
    (a sitter by its bench's footprint)."""
    rng = stream(seed, "people_postures")
    n_sit = int(rng.binomial(num_people, SITTING_SHARE))
    n_stand = int(rng.binomial(num_people - n_sit, STANDING_SHARE))
    n_stand = min(n_stand, num_people - n_sit - 1)  # at least one walker stays
    sitting = np.arange(n_sit + n_stand) < n_sit
    xy = np.zeros((0, 2))
    for s in sitting:
        xy = np.vstack([xy, _free_point(rng, area, 1.0, xy, 1.5, obstacles, (SITTING_RADIUS if s else STANDING_RADIUS) + 0.3)])
    n = len(sitting)
    return Stationary(xy, rng.uniform(-math.pi, math.pi, n), rng.uniform(0, 2 * math.pi, n), sitting)


def join_stationary(walkers: list[FramePeople], still: Stationary) -> list[FramePeople]:
    """Each frame of ``walkers`` with the ``still`` people added after them (the next person ids)."""
    n = len(still.xy)
    out = []
    for p in walkers:
        ids = np.concatenate([p.person_id, len(p) + np.arange(n)])
        out.append(
            FramePeople(
                p.frame,
                ids,
                np.concatenate([p.xy, still.xy]),
                np.concatenate([p.yaw, still.yaw]),
                np.concatenate([p.phase, still.phase]),
                np.concatenate([p.gait, np.where(still.sitting, 0.0, STANDING_GAIT)]),
                np.concatenate([np.zeros(len(p), bool), still.sitting]),
            )
        )
    return out
