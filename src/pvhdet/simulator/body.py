"""The body model: spheres and rings whose hulls are the body parts, their proportions, and posing.

A person is 41 spheres (head, hair, joints, hands, feet, backpack corners, bags) and 17 horizontal
ellipse rings (torso, pelvis, skirt and a jacket's open front). Each body :class:`Part` is the
convex hull of some of them; which parts a person has and their colours follow the
person's :class:`~pvhdet.simulator.people.Appearance` (:func:`part_table`).
:func:`pose_bodies` places the spheres and rings of every person of a frame: legs and arms
swing with the gait phase, the pelvis drops so that the lower foot stands on the ground; a
sitting person's thighs are level and shins upright, hands on the lap.

Every length below is a fraction of the person's height; "x build" marks widths that also
scale with the person's build factor. Angles are radians; gait-driven angles are their values
at full stride (gait amplitude 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pvhdet.simulator.people import FLAGS, SLOTS, Appearance, FramePeople

# --------------------------------------------------------------------------------------------
# Proportions

# Legs. The thigh swings forward and back with the gait; the knee bends a little all through the
# stride and more while its leg swings forward.
HIP_HEIGHT = 0.53  # hip joints above the ground, before the pelvis drops onto the lower foot
HIP_HALF_SPACING = 0.052  # each hip joint's lateral offset from the body axis, x build
THIGH_LENGTH = 0.245  # hip to knee
SHIN_LENGTH = 0.245  # knee to ankle
ANKLE_HEIGHT = 0.04  # ankle of the lower foot above the ground
THIGH_SWING = 0.32  # thigh angle amplitude about the vertical
KNEE_BEND = 0.08  # knee bend all through the stride
KNEE_SWING_BEND = 0.7  # extra knee bend times the forward swing (cos of the phase, when positive)
HIP_RADIUS = 0.048  # x build
KNEE_RADIUS = 0.034  # the thigh's knee sphere
SHIN_KNEE_RADIUS = 0.033  # the shin's knee sphere (same centre)
ANKLE_RADIUS = 0.024
HEEL_BACK = 0.02  # heel centre behind the ankle
HEEL_DROP = 0.018  # heel centre below the ankle
HEEL_RADIUS = 0.022
TOE_FORWARD = 0.085  # toe centre ahead of the ankle
TOE_DROP = 0.02  # toe centre below the ankle
TOE_RADIUS = 0.02
FOOT_CENTRE = 0.0315  # forward offset of the middle of a foot (heel's back .. toe's front) from the ankle

# Arms. They hang slightly out to the side and swing opposite to the same side's leg; the elbow
# bends more the faster the stride.
SHOULDER_HEIGHT = 0.805  # before the pelvis drop
SHOULDER_HALF_SPACING = 0.105  # each shoulder joint's lateral offset, x build
UPPER_ARM_LENGTH = 0.17  # shoulder to elbow
FOREARM_LENGTH = 0.15  # elbow to wrist
HAND_OFFSET = 0.035  # hand centre beyond the wrist, along the forearm
ARM_ABDUCTION = 0.09  # angle of both arm segments out to the side
ARM_SWING = 0.35  # upper arm angle amplitude about the vertical
ELBOW_BEND = 0.15  # elbow bend when standing
ELBOW_SWING_BEND = 0.35  # extra elbow bend times the gait amplitude
SHOULDER_RADIUS = 0.031  # x build
ELBOW_RADIUS = 0.025  # the upper arm's elbow sphere
FOREARM_ELBOW_RADIUS = 0.023  # the forearm's elbow sphere (same centre)
WRIST_RADIUS = 0.019
HAND_RADIUS = 0.022


class Placement(NamedTuple):
    """A sphere fixed in a person's frame (its centre before the pelvis drop)."""

    height: float  # above the ground
    forward: float  # along the heading
    radius: float


# Head, hair and hat: spheres on the body axis.
HEAD_SPHERES = {
    "cranium": Placement(0.944, 0.0, 0.047),
    "jaw": Placement(0.895, 0.012, 0.04),
    "neck": Placement(0.855, 0.0, 0.03),
    "hair": Placement(0.951, -0.012, 0.049),  # the hair over the cranium
    "hair_back": Placement(0.912, -0.022, 0.038),
    "fringe": Placement(0.962, 0.014, 0.034),
    "hair_top": Placement(0.93, -0.03, 0.045),  # long hair: from the back of the crown ...
    "hair_low": Placement(0.82, -0.045, 0.042),  # ... down to the shoulder blades
    "hat": Placement(0.958, -0.004, 0.05),
}
EYE_HEIGHT = 0.929
EYE_FORWARD = 0.04
EYE_HALF_SPACING = 0.017  # each eye's lateral offset
EYE_RADIUS = 0.0052

# Backpack: a hull of four corner spheres on the back.
BACKPACK_TOP = 0.78  # height of the upper corners
BACKPACK_BOTTOM = 0.63  # height of the lower corners
BACKPACK_FORWARD = -0.078  # behind the body axis
BACKPACK_HALF_WIDTH = 0.06  # each corner's lateral offset
BACKPACK_CORNER_RADIUS = 0.035


# Bags (domain randomization people_accessories): a handbag hangs below the right hand, a
# shoulder bag at the left hip; each is the hull of two spheres.
HANDBAG_DROP = (0.045, 0.11)  # the two sphere centres below the hand
HANDBAG_RADIUS = 0.033
SHOULDER_BAG_HEIGHT = 0.55
SHOULDER_BAG_SIDE = 0.125  # lateral offset, x build
SHOULDER_BAG_REACH = 0.035  # the spheres' offsets ahead of and behind the hip
SHOULDER_BAG_RADIUS = 0.045

# Sitting (people_postures): thigh and knee angles, upper arm forward swing and elbow bend.
SIT_THIGH = 1.45  # thigh angle forward of the vertical (level: pi / 2)
SIT_KNEE = 1.45  # knee bend (the shin is upright when it equals SIT_THIGH)
SIT_ARM = 0.35
SIT_ELBOW = 1.1


class Ring(NamedTuple):
    """A horizontal ellipse around the body axis (its centre before the pelvis drop)."""

    height: float  # above the ground
    half_width: float  # lateral half-axis, x build (except the jacket strip's)
    half_depth: float  # half-axis along the heading, x build
    forward: float  # centre offset along the heading


TORSO_RINGS = (
    Ring(0.56, 0.092, 0.060, 0.0),  # waist
    Ring(0.62, 0.086, 0.058, 0.004),  # belly
    Ring(0.68, 0.090, 0.062, 0.008),  # lower chest
    Ring(0.73, 0.098, 0.066, 0.010),  # chest
    Ring(0.775, 0.106, 0.062, 0.006),  # upper chest
    Ring(0.805, 0.108, 0.055, 0.0),  # shoulder line
    Ring(0.835, 0.07, 0.045, 0.0),  # top of the shoulders
    Ring(0.852, 0.04, 0.035, 0.0),  # base of the neck
)
PELVIS_RINGS = (
    Ring(0.47, 0.085, 0.058, 0.0),  # crotch
    Ring(0.52, 0.094, 0.062, 0.0),  # hips
    Ring(0.575, 0.091, 0.060, 0.0),  # waistband
)
SKIRT_RINGS = (
    Ring(0.62, 0.088, 0.060, 0.0),  # waist
    Ring(0.50, 0.120, 0.090, 0.0),  # hips
    Ring(0.36, 0.140, 0.110, 0.0),  # hem
)
STRIP_RINGS = (  # an open jacket's front: a thin strip of shirt in front of the torso
    Ring(0.60, 0.03, 0.004, 0.062),
    Ring(0.70, 0.03, 0.004, 0.070),
    Ring(0.80, 0.03, 0.004, 0.060),
)

# --------------------------------------------------------------------------------------------
# Spheres and rings

SPHERES = (
    "cranium", "jaw", "neck", "eye_L", "eye_R", "hair", "hair_back", "fringe", "hair_top", "hair_low", "hat",
    "shoulder_L", "elbow_L", "elbow2_L", "wrist_L", "hand_L",
    "shoulder_R", "elbow_R", "elbow2_R", "wrist_R", "hand_R",
    "hip_L", "knee_L", "knee2_L", "ankle_L", "heel_L", "toe_L",
    "hip_R", "knee_R", "knee2_R", "ankle_R", "heel_R", "toe_R",
    "bag_ul", "bag_ur", "bag_ll", "bag_lr",
    "handbag_top", "handbag_bottom", "shoulder_bag_front", "shoulder_bag_back",
)  # fmt: skip
SPHERE_INDEX = {n: i for i, n in enumerate(SPHERES)}
RINGS = TORSO_RINGS + PELVIS_RINGS + SKIRT_RINGS + STRIP_RINGS
# Where each group sits in RINGS.
TORSO = range(0, len(TORSO_RINGS))
PELVIS = range(TORSO.stop, TORSO.stop + len(PELVIS_RINGS))
SKIRT = range(PELVIS.stop, PELVIS.stop + len(SKIRT_RINGS))
STRIP = range(SKIRT.stop, SKIRT.stop + len(STRIP_RINGS))

CIRCLE = np.stack([np.cos(np.arange(12) * math.pi / 6), np.sin(np.arange(12) * math.pi / 6)], 1)  # 12 x 2: a sphere's outline
RING_POINTS = 10  # outline points of a ring
_RING_ANGLES = np.arange(RING_POINTS) * 2 * math.pi / RING_POINTS

# The spheres whose hull casts each of a person's shadow blobs (legs; trunk and head).
SHADOW_GROUPS = (
    ("hip_L", "hip_R", "knee_L", "knee_R", "ankle_L", "ankle_R", "heel_L", "toe_L", "heel_R", "toe_R"),
    ("hip_L", "hip_R", "shoulder_L", "shoulder_R", "neck", "cranium", "hair"),
)

# --------------------------------------------------------------------------------------------
# Parts


@dataclass(frozen=True)
class Part:
    """A body part: hull of ``spheres`` and ``rings``, coloured by ``colour`` (an Appearance slot,
    or a rule of :func:`_albedo`), drawn when ``when`` holds; ``axis`` (two sphere names, "z" or
    None) orients its shading normal; ``bias`` (metres) draws it that much later than its depth
    says; ``detail`` parts (eyes) lie inside another part's outline: drawn on people at least
    ``views.DETAIL_PIXELS`` tall only, and not labelled."""

    name: str
    spheres: tuple[str, ...] = ()
    rings: tuple[int, ...] = ()  # indices into RINGS
    colour: str = "skin"
    when: str = "always"
    axis: tuple[str, str] | str | None = None
    bias: float = 0.0
    detail: bool = False


def _limb(name: str, a: str, b: str, colour: str, when: str = "always") -> list[Part]:
    return [Part(f"{name}_{s}", (f"{a}_{s}", f"{b}_{s}"), (), colour, when, (f"{a}_{s}", f"{b}_{s}")) for s in "LR"]


PARTS = (
    [
        Part("head", ("neck", "jaw", "cranium")),
        Part("eye_L", ("eye_L",), colour="eyes", detail=True),
        Part("eye_R", ("eye_R",), colour="eyes", detail=True),
        Part("hair", ("hair", "hair_back"), colour="hair", when="!hat&!bald"),
        Part("fringe", ("fringe",), colour="hair", when="!hat&!bald"),
        Part("long_hair", ("hair_top", "hair_low"), colour="hair", when="long_hair&!hat&!bald", axis=("hair_top", "hair_low")),
        Part("hat", ("hat",), colour="hat", when="hat"),
        Part("torso", (), tuple(TORSO), colour="top", axis="z", bias=0.02),
        Part("stripe1", (), tuple(TORSO[1:3]), colour="shirt2", when="stripes&!jacket", axis="z", bias=0.03),  # belly .. lower chest
        Part("stripe2", (), tuple(TORSO[3:5]), colour="shirt2", when="stripes&!jacket", axis="z", bias=0.03),  # chest .. upper chest
        Part("strip", (), tuple(STRIP), colour="shirt", when="jacket", axis="z", bias=0.03),
        Part("backpack", ("bag_ul", "bag_ur", "bag_ll", "bag_lr"), colour="bag", when="backpack", axis="z"),
        Part("pelvis", (), tuple(PELVIS), colour="trousers", when="!skirt", axis="z"),
        Part("skirt", (), tuple(SKIRT), colour="trousers", when="skirt", axis="z", bias=0.05),
    ]
    + _limb("upper_arm", "shoulder", "elbow", "top")
    + _limb("forearm", "elbow2", "wrist", "sleeve")
    + [Part(f"hand_{s}", (f"hand_{s}",)) for s in "LR"]
    + _limb("thigh", "hip", "knee", "upper_leg")
    + _limb("shin", "knee2", "ankle", "lower_leg")
    + _limb("foot", "heel", "toe", "shoes")
    + [
        Part("handbag", ("handbag_top", "handbag_bottom"), colour="bag", when="handbag", axis=("handbag_top", "handbag_bottom")),
        Part("shoulder_bag", ("shoulder_bag_front", "shoulder_bag_back"), colour="bag", when="shoulder_bag", axis="z"),
    ]
)


def _part_point_index() -> list[np.ndarray]:
    """For each part, indices into a person's flat outline points [S*12 circle points, R*K ring points]."""
    out = []
    nc = len(CIRCLE)
    for p in PARTS:
        idx = [np.arange(SPHERE_INDEX[s] * nc, (SPHERE_INDEX[s] + 1) * nc) for s in p.spheres]
        base = len(SPHERES) * nc
        idx += [np.arange(base + r * RING_POINTS, base + (r + 1) * RING_POINTS) for r in p.rings]
        out.append(np.concatenate(idx))
    return out


def _membership() -> np.ndarray:
    """NPART x (S + R) weights: a part's centre is the mean of its spheres' and rings' centres."""
    m = np.zeros((len(PARTS), len(SPHERES) + len(RINGS)))
    for k, p in enumerate(PARTS):
        m[k, [SPHERE_INDEX[s] for s in p.spheres]] = 1
        m[k, [len(SPHERES) + r for r in p.rings]] = 1
    return m / m.sum(1, keepdims=True)


PART_POINTS = _part_point_index()  # NPART arrays of outline point indices
PART_MEMBERS = _membership()  # NPART x (S + R)
PART_BIAS = np.array([p.bias for p in PARTS])  # NPART metres
PART_AXES = [p.axis for p in PARTS]
PART_DETAIL = np.array([p.detail for p in PARTS])  # NPART bool

# --------------------------------------------------------------------------------------------
# Part tables: which parts each person has, in which colours


def _when(rule: str, flags: np.ndarray) -> np.ndarray:
    """Evaluate ``a&!b`` style rules over P x len(FLAGS) booleans -> P."""
    out = np.ones(len(flags), bool)
    if rule == "always":
        return out
    for term in rule.split("&"):
        neg = term.startswith("!")
        col = flags[:, FLAGS.index(term.lstrip("!"))]
        out &= ~col if neg else col
    return out


EYE_DARKNESS = 0.35  # the eyes' colour, times the skin's


def _slot(rule: str, app: Appearance) -> np.ndarray:
    """The Appearance slot per person (P ints) of a colour rule: a slot name or
    top/sleeve/upper_leg/lower_leg/eyes (eyes: the skin's, darkened by EYE_DARKNESS)."""
    s = SLOTS.index
    flag = lambda f: app.flag[:, FLAGS.index(f)]
    top = np.where(flag("jacket"), s("shirt2"), s("shirt"))
    rules = {
        "top": top,
        "sleeve": np.where(flag("short_sleeves") & ~flag("jacket"), s("skin"), top),
        "upper_leg": np.where(flag("skirt"), s("skin"), s("trousers")),
        "lower_leg": np.where(flag("skirt") | flag("shorts"), s("skin"), s("trousers")),
        "eyes": np.full(len(app.flag), s("skin")),
    }
    return rules[rule] if rule in rules else np.full(len(app.flag), s(rule))


@dataclass(frozen=True)
class PartTable:
    """Per-person part switches, colours and clothing patterns (from the Appearance, fixed over frames)."""

    enabled: np.ndarray  # P x NPART bool
    albedo: np.ndarray  # P x NPART x 3 RGB
    pattern: np.ndarray  # P x NPART int (patterns.PATTERNS; 0 plain)
    pattern_colour: np.ndarray  # P x NPART x 3 RGB
    pattern_scale: np.ndarray  # P x NPART metres
    sphere_used: np.ndarray  # P x S bool: the sphere belongs to an enabled part
    ring_used: np.ndarray  # P x R bool


def part_table(app: Appearance) -> PartTable:
    enabled = np.stack([_when(p.when, app.flag) for p in PARTS], 1)
    slot = np.stack([_slot(p.colour, app) for p in PARTS], 1)  # P x NPART
    person = np.arange(len(slot))[:, None]
    albedo = app.colour[person, slot]
    eyes = np.array([p.colour == "eyes" for p in PARTS])
    albedo[:, eyes] = albedo[:, eyes] * EYE_DARKNESS
    pattern = np.where(eyes, 0, app.pattern[person, slot])
    S, R = len(SPHERES), len(RINGS)
    sm = np.zeros((len(PARTS), S), bool)
    rm = np.zeros((len(PARTS), R), bool)
    for k, p in enumerate(PARTS):
        sm[k, [SPHERE_INDEX[s] for s in p.spheres]] = True
        rm[k, list(p.rings)] = True
    return PartTable(
        enabled, albedo, pattern, app.pattern_colour[person, slot], app.pattern_scale[person, slot], (enabled @ sm) > 0, (enabled @ rm) > 0
    )


# --------------------------------------------------------------------------------------------
# Posing


@dataclass(frozen=True)
class Body:
    """The posed bodies of N people in world metres."""

    centres: np.ndarray  # N x S x 3 sphere centres
    radii: np.ndarray  # N x S
    ring_centre: np.ndarray  # N x R x 3
    ring_axes: np.ndarray  # N x R x 2 (lateral, depth) half-axes
    left: np.ndarray  # N x 3 unit lateral direction
    forward: np.ndarray  # N x 3 unit heading
    rows: np.ndarray  # N appearance rows

    def ring_points(self, centre: np.ndarray | None = None, scale: float = 1.0) -> np.ndarray:
        """N x R x K x 3 outline points of the rings (optionally moved/shrunk)."""
        c = self.ring_centre if centre is None else centre
        a = self.ring_axes[..., 0:1] * scale
        b = self.ring_axes[..., 1:2] * scale
        cos, sin = np.cos(_RING_ANGLES), np.sin(_RING_ANGLES)
        return c[:, :, None] + (a * cos)[..., None] * self.left[:, None, None] + (b * sin)[..., None] * self.forward[:, None, None]


def seat_height(height: float, build: float) -> float:
    """The seat a person of ``height`` (metres) and ``build`` sits on: its top above the ground (metres)."""
    hip = ANKLE_HEIGHT + THIGH_LENGTH * math.cos(SIT_THIGH) + SHIN_LENGTH * math.cos(SIT_THIGH - SIT_KNEE)
    return (hip - HIP_RADIUS * build) * height


def pose_bodies(people: FramePeople, app: Appearance) -> Body:
    """Articulated bodies: legs and arms swing with the gait phase (amplitude ``gait``; the
    person's stride and phase offset turn the walked phase into theirs), the pelvis drops so that
    the lower foot stands on the ground; proportions follow the person's height. Sitting people
    (``people.sitting``) sit on a seat ``seat_height`` high. The body stands so that its position
    is the centre of its footprint (a sitter's: of the footprint it has standing)."""
    rows = app.rows(people.person_id)
    N = len(people)
    h = app.height[rows][:, None]  # N x 1 metres
    bw = app.build[rows][:, None]  # N x 1 width factor
    yaw, ph, a = people.yaw, people.phase / app.stride[rows] + app.phase_offset[rows], people.gait
    sit = (np.zeros(N, bool) if people.sitting is None else people.sitting)[:, None]
    fwd = np.stack([np.cos(yaw), np.sin(yaw), np.zeros(N)], 1)
    lft = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros(N)], 1)
    up = np.array([0.0, 0.0, 1.0])
    base = np.column_stack([people.xy, np.zeros(N)]) - FOOT_CENTRE * h * fwd  # the position is the footprint's centre
    at = lambda z, f=0.0, side=0.0: base + up * (z * h) + fwd * (f * h) + lft * (side * h)
    c, r = {}, {}

    def put(name: str, centre: np.ndarray, radius: np.ndarray) -> None:
        c[name], r[name] = centre, np.broadcast_to(radius, (N, 1))[:, 0]

    sin, cos = np.sin(ph), np.cos(ph)
    thigh, shin, ankle_h = THIGH_LENGTH * h, SHIN_LENGTH * h, ANKLE_HEIGHT * h
    legs = {}
    for s, sign in (("L", 1.0), ("R", -1.0)):
        alpha = np.where(sit, SIT_THIGH, (a * THIGH_SWING * sign * sin)[:, None])  # thigh forward of the vertical
        beta = np.where(sit, SIT_KNEE, (a * (KNEE_BEND + KNEE_SWING_BEND * np.maximum(0.0, sign * cos)))[:, None])  # knee bend
        hip = at(HIP_HEIGHT, 0, sign * HIP_HALF_SPACING * bw)
        knee = hip + thigh * (np.sin(alpha) * fwd - np.cos(alpha) * up)
        ankle = knee + shin * (np.sin(alpha - beta) * fwd - np.cos(alpha - beta) * up)
        legs[s] = (hip, knee, ankle)
    drop = np.minimum(legs["L"][2][:, 2], legs["R"][2][:, 2])[:, None] - ankle_h  # lower foot on the ground
    for s in "LR":
        hip, knee, ankle = (p - up * drop for p in legs[s])
        put(f"hip_{s}", hip, HIP_RADIUS * h * bw)
        put(f"knee_{s}", knee, KNEE_RADIUS * h)
        put(f"knee2_{s}", knee, SHIN_KNEE_RADIUS * h)
        put(f"ankle_{s}", ankle, ANKLE_RADIUS * h)
        put(f"heel_{s}", ankle - HEEL_BACK * h * fwd - HEEL_DROP * h * up, HEEL_RADIUS * h)
        put(f"toe_{s}", ankle + TOE_FORWARD * h * fwd - TOE_DROP * h * up, TOE_RADIUS * h)
    lift = lambda p: p - up * drop
    for s, sign in (("L", 1.0), ("R", -1.0)):
        gamma = np.where(sit, SIT_ARM, (-a * ARM_SWING * sign * sin * app.arm_swing[rows])[:, None])  # upper arm forward of the vertical
        delta = np.where(sit, SIT_ELBOW, (ELBOW_BEND + ELBOW_SWING_BEND * a)[:, None])  # elbow bend
        side = sign * lft
        shoulder = lift(at(SHOULDER_HEIGHT, 0, sign * SHOULDER_HALF_SPACING * bw))
        d1 = np.cos(ARM_ABDUCTION) * (np.sin(gamma) * fwd - np.cos(gamma) * up) + np.sin(ARM_ABDUCTION) * side
        d2 = np.cos(ARM_ABDUCTION) * (np.sin(gamma + delta) * fwd - np.cos(gamma + delta) * up) + np.sin(ARM_ABDUCTION) * side
        elbow = shoulder + UPPER_ARM_LENGTH * h * d1
        wrist = elbow + FOREARM_LENGTH * h * d2
        put(f"shoulder_{s}", shoulder, SHOULDER_RADIUS * h * bw)
        put(f"elbow_{s}", elbow, ELBOW_RADIUS * h)
        put(f"elbow2_{s}", elbow, FOREARM_ELBOW_RADIUS * h)
        put(f"wrist_{s}", wrist, WRIST_RADIUS * h)
        put(f"hand_{s}", wrist + HAND_OFFSET * h * d2, HAND_RADIUS * h)
    for name, p in HEAD_SPHERES.items():
        put(name, lift(at(p.height, p.forward)), p.radius * h)
    for s, sign in (("L", 1.0), ("R", -1.0)):
        put(f"eye_{s}", lift(at(EYE_HEIGHT, EYE_FORWARD, sign * EYE_HALF_SPACING)), EYE_RADIUS * h)
    for name, z, lat in (("bag_ul", BACKPACK_TOP, 1), ("bag_ur", BACKPACK_TOP, -1), ("bag_ll", BACKPACK_BOTTOM, 1), ("bag_lr", BACKPACK_BOTTOM, -1)):
        put(name, lift(at(z, BACKPACK_FORWARD, lat * BACKPACK_HALF_WIDTH)), BACKPACK_CORNER_RADIUS * h)
    for name, drop_below in zip(("handbag_top", "handbag_bottom"), HANDBAG_DROP):
        put(name, c["hand_R"] - up * (drop_below * h), HANDBAG_RADIUS * h)
    for name, reach in (("shoulder_bag_front", SHOULDER_BAG_REACH), ("shoulder_bag_back", -SHOULDER_BAG_REACH)):
        put(name, lift(at(SHOULDER_BAG_HEIGHT, reach, SHOULDER_BAG_SIDE * bw)), SHOULDER_BAG_RADIUS * h)
    rings = np.array(RINGS)  # R x 4 (height, half_width, half_depth, forward)
    ring_z = rings[None, :, 0, None] * h[:, None] - drop[:, None]  # N x R x 1
    ring_centre = base[:, None] + up * ring_z + fwd[:, None] * (rings[None, :, 3, None] * h[:, None])
    lateral_scale = np.where(np.arange(len(RINGS)) >= STRIP.start, 1.0, bw)  # the jacket strip keeps its width
    ring_axes = np.stack([rings[None, :, 1] * h * lateral_scale, rings[None, :, 2] * h * bw], -1)
    centres = np.stack([c[n] for n in SPHERES], 1)
    radii = np.stack([r[n] for n in SPHERES], 1)
    return Body(centres, radii, ring_centre, ring_axes, lft, fwd, rows)
