"""The renderer: a :class:`~pvhdet.data.synthetic.scene.Scene` to images, masks and boxes, with OpenCV.

Two layers per view:

- The static layer (:func:`render_static`, once per camera): sky, the textured ground (each
  textured face is one ``cv2.warpPerspective`` of its texture by the face plane's homography),
  occluders and buildings (convex faces, back-face culled, per-pixel depth test), the occluders'
  soft shadows on the ground and distance haze. It is rendered at ``supersample`` x the image
  size and reduced with area averaging (anti-aliasing); the per-pixel depth of the nearest
  occluding surface is kept (min-pooled) for the people's occlusion test.
- People (:func:`render_view`, per frame): each body part is the convex hull of the projected
  outlines of a few spheres (limbs, head, hands, feet) and horizontal ellipse rings (torso,
  pelvis, skirt), filled with ``cv2.fillConvexPoly`` far-to-near (painter's algorithm) in a
  Lambert-shaded base colour plus a highlight towards the sun. The same polygons fill a label
  buffer; a person pixel is visible where its part is nearer than the static occluders, which
  gives exact occlusion-aware instance masks. Shadows of people are soft blobs cast along the
  sun onto the ground.

Annotation boxes are the extent of the full (amodal) projected body at the calibration's image
size: ``ymax`` is the sole of the lower foot, ``ymin`` the top of the head.

Pixel convention: OpenCV's (pixel centres at integers); images are drawn with
``Camera.resized`` cameras, which carry the exact half-pixel scaling.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.data.formats import FrameAnnotation
from pvhdet.data.synthetic.scene import FLAGS, SLOTS, Appearance, Face, FramePeople, Lighting, Scene, Solid
from pvhdet.geometry import Camera, WorldGrid

NEAR = 0.05  # metres: static faces are clipped at this visible depth
PERSON_NEAR = 0.3  # metres: people with any part nearer than this to a camera are not drawn there
MIN_VISIBLE_FULLRES_PIXELS = 20  # fewer visible pixels (at calibration size) = not visible in that view
SHIFT = 4  # fixed-point bits of polygon coordinates (1/16 pixel)
CIRCLE = np.stack([np.cos(np.arange(12) * math.pi / 6), np.sin(np.arange(12) * math.pi / 6)], 1)  # 12 x 2
RING_POINTS = 10
_RING_ANGLES = np.arange(RING_POINTS) * 2 * math.pi / RING_POINTS


def project(camera: Camera, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World points ... x 3 -> pixels ... x 2 and visible depth ... (``depth_sign`` x camera z).

    The numpy twin of :meth:`Camera.project` for any leading shape, written elementwise so it
    neither needs torch nor starts BLAS threads in the render workers.
    """
    P = camera.pix_T_world
    h = xyz[..., 0:1] * P[:, 0] + xyz[..., 1:2] * P[:, 1] + xyz[..., 2:3] * P[:, 2] + P[:, 3]
    w = h[..., 2]
    safe = np.where(np.abs(w) < 1e-9, 1e-9, w)
    return h[..., :2] / safe[..., None], camera.depth_sign * w


def _bgr(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., ::-1]


# --------------------------------------------------------------------------------------------
# Static layer


@dataclass(frozen=True)
class StaticLayer:
    """One camera's static world at the image size. Colours are BGR.

    ``image = lit * (1 - shadow_strength * shadow) + haze`` (uint8); people's shadows are
    composed with the same formula, taking the max with ``shadow`` where ``ground`` shows.
    """

    image: np.ndarray  # H x W x 3 uint8
    lit: np.ndarray  # H x W x 3 float32, unshadowed colour times (1 - haze factor)
    haze: np.ndarray  # H x W x 3 float32, haze colour times the haze factor
    shadow: np.ndarray  # H x W float32 in [0, 1], static shadows on the ground
    ground: np.ndarray  # H x W float32 in [0, 1], share of the pixel that shows ground
    occluder_depth: np.ndarray  # H x W float32, visible depth of the nearest occluder, inf if none
    shadow_strength: float


def shadow_strength(lighting: Lighting) -> float:
    """Fraction of light a shadow removes from the ground: 1 - ambient / (ambient + direct)."""
    direct = lighting.diffuse * max(lighting.sun[2], 0.0)
    return 0.9 * direct / (lighting.ambient + direct)


def _camera_rays(camera: Camera) -> np.ndarray:
    """Unit world directions (forward, H x W x 3) of the rays through every pixel centre."""
    H, W = camera.image_size
    u, v = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    pix = np.stack([u, v, np.ones_like(u)], -1)
    d = pix @ (camera.depth_sign * camera.R.T @ np.linalg.inv(camera.K)).T
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def _clip_near(cam_pts: np.ndarray, sign: int, near: float) -> np.ndarray:
    """Sutherland-Hodgman clip of a polygon (k x 3 camera coordinates) to ``sign * z >= near``."""
    out = []
    k = len(cam_pts)
    for i in range(k):
        a, b = cam_pts[i], cam_pts[(i + 1) % k]
        da, db = sign * a[2] - near, sign * b[2] - near
        if da >= 0:
            out.append(a)
        if (da >= 0) != (db >= 0):
            out.append(a + (b - a) * (da / (da - db)))
    return np.array(out).reshape(-1, 3)


def _face_pixels(vertices: np.ndarray, camera: Camera) -> tuple[np.ndarray, tuple[int, int, int, int]] | None:
    """Mask of the face's visible part and its bbox (x0, y0, x1, y1), or None if off-screen."""
    cam_pts = vertices @ camera.R.T + camera.t
    clipped = _clip_near(cam_pts, camera.depth_sign, NEAR)
    if len(clipped) < 3:
        return None
    h = clipped @ camera.K.T
    uv = h[:, :2] / h[:, 2:3]
    H, W = camera.image_size
    x0, y0 = np.floor(uv.min(0)).astype(int) - 1
    x1, y1 = np.ceil(uv.max(0)).astype(int) + 2
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
    if x1 <= x0 or y1 <= y0:
        return None
    mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
    pts = np.round((uv - [x0, y0]) * (1 << SHIFT)).astype(np.int64)
    pts = np.clip(pts, -(1 << 26), 1 << 26).astype(np.int32)
    cv2.fillConvexPoly(mask, cv2.convexHull(pts), 1, cv2.LINE_8, SHIFT)
    return mask.astype(bool), (x0, y0, x1, y1)


def _face_depth(face: Face, camera: Camera, box: tuple[int, int, int, int]) -> np.ndarray:
    """Visible depth of the face's plane at every pixel of ``box``."""
    x0, y0, x1, y1 = box
    n_c = camera.R @ face.normal
    d_c = n_c @ (camera.R @ face.vertices[0] + camera.t)
    g = n_c @ np.linalg.inv(camera.K)
    u, v = np.meshgrid(np.arange(x0, x1, dtype=np.float64), np.arange(y0, y1, dtype=np.float64))
    denom = g[0] * u + g[1] * v + g[2]
    with np.errstate(divide="ignore"):
        z = camera.depth_sign * d_c / denom
    return np.where(z > 0, z, np.inf)


def _face_colour(face: Face, camera: Camera, box, lighting: Lighting) -> np.ndarray:
    """Lambert-shaded RGB float32 colour of the face over ``box`` (texture warped by the plane homography)."""
    x0, y0, x1, y1 = box
    shade = lighting.ambient + lighting.diffuse * max(float(face.normal @ lighting.sun), 0.0)
    if face.texture is None:
        return np.broadcast_to((face.albedo * shade).astype(np.float32), (y1 - y0, x1 - x0, 3))
    v = face.vertices
    u_dir = (v[1] - v[0]) / np.linalg.norm(v[1] - v[0])
    w_dir = np.cross(face.normal, u_dir)
    s = face.texel
    world_T_tex = np.column_stack([s * u_dir, s * w_dir, v[0] + 0.5 * s * (u_dir + w_dir)])  # 3 x 3
    P = camera.pix_T_world
    pix_T_tex = P[:, :3] @ world_T_tex
    pix_T_tex[:, 2] += P[:, 3]
    shift = np.array([[1.0, 0, -x0], [0, 1.0, -y0], [0, 0, 1.0]])
    warped = cv2.warpPerspective(face.texture, shift @ pix_T_tex, (x1 - x0, y1 - y0), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REFLECT)
    return warped.astype(np.float32) * np.float32(shade / 255.0) * face.albedo.astype(np.float32)


def _sky(camera: Camera, lighting: Lighting) -> np.ndarray:
    """RGB float32 sky: horizon colour blending to the zenith colour with ray elevation."""
    up = _camera_rays(camera)[..., 2:3].astype(np.float32)
    t = np.clip(up / 0.45, 0, 1) ** 0.7
    return (1 - t) * lighting.sky_horizon.astype(np.float32) + t * lighting.sky_top.astype(np.float32)


def _ground_shadow_polygon(points: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """Convex hull (k x 3, on z=0) of ``points`` (N x 3, z >= 0) cast along ``sun`` onto the ground."""
    g = points[:, :2] - points[:, 2:3] / sun[2] * sun[:2]
    hull = cv2.convexHull(g.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    return np.column_stack([hull, np.zeros(len(hull))])


def render_static(solids: list[Solid], camera: Camera, lighting: Lighting, supersample: int = 2) -> StaticLayer:
    """The static layer of ``camera`` (at its ``image_size``) for ``solids``.

    Faces that do not occlude (the ground) are painted in list order; occluding faces are
    depth-tested among themselves and always cover the ground (they stand on it).
    """
    H, W = camera.image_size
    ss = supersample
    cam = camera.resized(H * ss, W * ss)
    colour = _sky(cam, lighting)
    ground_depth = np.full((H * ss, W * ss), np.inf, np.float32)
    occ = np.full((H * ss, W * ss), np.inf, np.float32)
    front = cam.centre
    for solid in solids:
        for face in solid.faces:
            if face.normal @ (front - face.vertices[0]) <= 0:
                continue  # back face
            hit = _face_pixels(face.vertices, cam)
            if hit is None:
                continue
            mask, box = hit
            x0, y0, x1, y1 = box
            depth = _face_depth(face, cam, box)
            if face.occludes:
                write = mask & (depth < occ[y0:y1, x0:x1])
                occ[y0:y1, x0:x1][write] = depth[write]
                colour[y0:y1, x0:x1][write] = _face_colour(face, cam, box, lighting)[write]
            else:
                on_plane = mask & np.isfinite(depth)
                ground_depth[y0:y1, x0:x1][on_plane] = depth[on_plane]
                write = on_plane & (occ[y0:y1, x0:x1] == np.inf)
                colour[y0:y1, x0:x1][write] = _face_colour(face, cam, box, lighting)[write]
    is_ground = ((occ == np.inf) & np.isfinite(ground_depth)).astype(np.float32)
    shadow = np.zeros((H * ss, W * ss), np.uint8)
    if lighting.sun[2] > 0:
        for solid in solids:
            if not solid.shadow:
                continue
            poly = _ground_shadow_polygon(solid.vertices, lighting.sun)
            hit = _face_pixels(poly, cam)
            if hit is not None:
                mask, (x0, y0, x1, y1) = hit
                shadow[y0:y1, x0:x1][mask] = 255
    shadow_f = cv2.GaussianBlur(shadow.astype(np.float32) / 255.0, (0, 0), 1.2 * ss) * is_ground
    depth = np.minimum(occ, ground_depth)
    fog = np.where(np.isfinite(depth), 1.0 - np.exp(-depth / lighting.haze_distance), 0.0).astype(np.float32)[..., None]
    lit = colour * (1 - fog)
    haze = lighting.sky_horizon.astype(np.float32) * fog
    down = lambda a: cv2.resize(a, (W, H), interpolation=cv2.INTER_AREA)  # noqa: E731
    lit, haze, shadow_f, ground = (down(np.ascontiguousarray(_bgr(lit))) * 255, down(np.ascontiguousarray(_bgr(haze))) * 255,
                                   down(shadow_f), down(is_ground))
    k = shadow_strength(lighting)
    image = np.clip(lit * (1 - k * shadow_f[..., None]) + haze + 0.5, 0, 255).astype(np.uint8)
    occ_min = occ.reshape(H, ss, W, ss).min(axis=(1, 3))
    return StaticLayer(image, lit.astype(np.float32), haze.astype(np.float32), shadow_f, ground, occ_min, k)


# --------------------------------------------------------------------------------------------
# Body model: spheres, rings and parts

SPHERES = (
    "cranium", "jaw", "neck", "eye_L", "eye_R", "hair", "hair_back", "fringe", "hair_top", "hair_low", "hat",
    "shoulder_L", "elbow_L", "elbow2_L", "wrist_L", "hand_L",
    "shoulder_R", "elbow_R", "elbow2_R", "wrist_R", "hand_R",
    "hip_L", "knee_L", "knee2_L", "ankle_L", "heel_L", "toe_L",
    "hip_R", "knee_R", "knee2_R", "ankle_R", "heel_R", "toe_R",
    "bag_ul", "bag_ur", "bag_ll", "bag_lr",
)  # fmt: skip
# Rings: (z / height, lateral half-axis / height, depth half-axis / height, forward offset / height)
TORSO_RINGS = ((0.56, 0.092, 0.060, 0.0), (0.62, 0.086, 0.058, 0.004), (0.68, 0.090, 0.062, 0.008), (0.73, 0.098, 0.066, 0.010),
               (0.775, 0.106, 0.062, 0.006), (0.805, 0.108, 0.055, 0.0), (0.835, 0.07, 0.045, 0.0), (0.852, 0.04, 0.035, 0.0))
PELVIS_RINGS = ((0.47, 0.085, 0.058, 0.0), (0.52, 0.094, 0.062, 0.0), (0.575, 0.091, 0.060, 0.0))
SKIRT_RINGS = ((0.62, 0.088, 0.060, 0.0), (0.50, 0.120, 0.090, 0.0), (0.36, 0.140, 0.110, 0.0))
STRIP_RINGS = ((0.60, 0.03, 0.004, 0.062), (0.70, 0.03, 0.004, 0.070), (0.80, 0.03, 0.004, 0.060))
RINGS = TORSO_RINGS + PELVIS_RINGS + SKIRT_RINGS + STRIP_RINGS
_T, _P, _S, _J = 0, len(TORSO_RINGS), len(TORSO_RINGS) + len(PELVIS_RINGS), len(TORSO_RINGS) + len(PELVIS_RINGS) + len(SKIRT_RINGS)


@dataclass(frozen=True)
class Part:
    """A body part: hull of ``spheres`` and ``rings``, coloured by ``colour`` (an Appearance slot,
    or a rule below), drawn when ``when`` holds; ``axis`` (two sphere names, "z" or None) orients
    its shading normal; ``bias`` (metres) draws it that much later than its depth says;
    ``detail`` parts (eyes) lie inside another part's outline: drawn on people at least
    DETAIL_PIXELS tall only, and not labelled."""

    name: str
    spheres: tuple[str, ...] = ()
    rings: tuple[int, ...] = ()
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
        Part("hair", ("hair", "hair_back"), colour="hair", when="!hat"),
        Part("fringe", ("fringe",), colour="hair", when="!hat"),
        Part("long_hair", ("hair_top", "hair_low"), colour="hair", when="long_hair&!hat", axis=("hair_top", "hair_low")),
        Part("hat", ("hat",), colour="hat", when="hat"),
        Part("torso", (), tuple(range(_T, _P)), colour="top", axis="z", bias=0.02),
        Part("stripe1", (), (_T + 1, _T + 2), colour="shirt2", when="stripes&!jacket", axis="z", bias=0.03),
        Part("stripe2", (), (_T + 3, _T + 4), colour="shirt2", when="stripes&!jacket", axis="z", bias=0.03),
        Part("strip", (), tuple(range(_J, len(RINGS))), colour="shirt", when="jacket", axis="z", bias=0.03),
        Part("backpack", ("bag_ul", "bag_ur", "bag_ll", "bag_lr"), colour="bag", when="backpack", axis="z"),
        Part("pelvis", (), tuple(range(_P, _S)), colour="trousers", when="!skirt", axis="z"),
        Part("skirt", (), tuple(range(_S, _J)), colour="trousers", when="skirt", axis="z", bias=0.05),
    ]
    + _limb("upper_arm", "shoulder", "elbow", "top")
    + _limb("forearm", "elbow2", "wrist", "sleeve")
    + [Part(f"hand_{s}", (f"hand_{s}",)) for s in "LR"]
    + _limb("thigh", "hip", "knee", "upper_leg")
    + _limb("shin", "knee2", "ankle", "lower_leg")
    + _limb("foot", "heel", "toe", "shoes")
)
_SPHERE = {n: i for i, n in enumerate(SPHERES)}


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


def _albedo(rule: str, app: Appearance) -> np.ndarray:
    """RGB per person (P x 3) of a colour rule: an Appearance slot or top/sleeve/upper_leg/lower_leg."""
    slot = lambda s: app.colour[:, SLOTS.index(s)]  # noqa: E731
    flag = lambda f: app.flag[:, FLAGS.index(f)][:, None]  # noqa: E731
    top = np.where(flag("jacket"), slot("shirt2"), slot("shirt"))
    rules = {
        "top": top,
        "sleeve": np.where(flag("short_sleeves") & ~flag("jacket"), slot("skin"), top),
        "upper_leg": np.where(flag("skirt"), slot("skin"), slot("trousers")),
        "lower_leg": np.where(flag("skirt") | flag("shorts"), slot("skin"), slot("trousers")),
        "eyes": slot("skin") * 0.35,
    }
    return rules[rule] if rule in rules else slot(rule)


@dataclass(frozen=True)
class PartTable:
    """Per-person part switches and colours (from the Appearance, fixed over frames)."""

    enabled: np.ndarray  # P x NPART bool
    albedo: np.ndarray  # P x NPART x 3 RGB
    sphere_used: np.ndarray  # P x S bool: the sphere belongs to an enabled part
    ring_used: np.ndarray  # P x R bool


def part_table(app: Appearance) -> PartTable:
    enabled = np.stack([_when(p.when, app.flag) for p in PARTS], 1)
    albedo = np.stack([_albedo(p.colour, app) for p in PARTS], 1)
    S, R = len(SPHERES), len(RINGS)
    sm = np.zeros((len(PARTS), S), bool)
    rm = np.zeros((len(PARTS), R), bool)
    for k, p in enumerate(PARTS):
        sm[k, [_SPHERE[s] for s in p.spheres]] = True
        rm[k, list(p.rings)] = True
    return PartTable(enabled, albedo, (enabled @ sm) > 0, (enabled @ rm) > 0)


def _part_point_index() -> list[np.ndarray]:
    """For each part, indices into a person's flat outline points [S*12 circle points, R*K ring points]."""
    out = []
    nc = len(CIRCLE)
    for p in PARTS:
        idx = [np.arange(_SPHERE[s] * nc, (_SPHERE[s] + 1) * nc) for s in p.spheres]
        base = len(SPHERES) * nc
        idx += [np.arange(base + r * RING_POINTS, base + (r + 1) * RING_POINTS) for r in p.rings]
        out.append(np.concatenate(idx))
    return out


def _membership() -> np.ndarray:
    """NPART x (S + R) weights: a part's centre is the mean of its spheres' and rings' centres."""
    m = np.zeros((len(PARTS), len(SPHERES) + len(RINGS)))
    for k, p in enumerate(PARTS):
        m[k, [_SPHERE[s] for s in p.spheres]] = 1
        m[k, [len(SPHERES) + r for r in p.rings]] = 1
    return m / m.sum(1, keepdims=True)


PART_POINTS = _part_point_index()
_MEMBERS = _membership()
_BIAS = np.array([p.bias for p in PARTS])
_AXES = [p.axis for p in PARTS]
_DETAIL = np.array([p.detail for p in PARTS])
DETAIL_PIXELS = 40  # people at least this tall (pixels) get detail parts (eyes)
SHADOW_GROUPS = (
    ("hip_L", "hip_R", "knee_L", "knee_R", "ankle_L", "ankle_R", "heel_L", "toe_L", "heel_R", "toe_R"),
    ("hip_L", "hip_R", "shoulder_L", "shoulder_R", "neck", "cranium", "hair"),
)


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
        return (c[:, :, None] + (a * cos)[..., None] * self.left[:, None, None] + (b * sin)[..., None] * self.forward[:, None, None])


FOOT_CENTRE = 0.0315  # forward offset / height of the middle of a foot (heel .. toe) from the ankle


def pose_bodies(people: FramePeople, app: Appearance) -> Body:
    """Articulated bodies: legs and arms swing with the gait phase (amplitude ``gait``), the pelvis
    drops so that the lower foot stands on the ground; proportions follow the person's height.
    The body stands so that its position is the centre of its footprint."""
    rows = app.rows(people.person_id)
    N = len(people)
    h = app.height[rows][:, None]
    bw = app.build[rows][:, None]
    yaw, ph, a = people.yaw, people.phase, people.gait
    fwd = np.stack([np.cos(yaw), np.sin(yaw), np.zeros(N)], 1)
    lft = np.stack([-np.sin(yaw), np.cos(yaw), np.zeros(N)], 1)
    up = np.array([0.0, 0.0, 1.0])
    base = np.column_stack([people.xy, np.zeros(N)]) - FOOT_CENTRE * h * fwd  # the position is the footprint's centre
    at = lambda z, f=0.0, l=0.0: base + up * (z * h) + fwd * (f * h) + lft * (l * h)  # noqa: E731
    c, r = {}, {}

    def put(name: str, centre: np.ndarray, radius: np.ndarray) -> None:
        c[name], r[name] = centre, np.broadcast_to(radius, (N, 1))[:, 0]

    sin, cos = np.sin(ph), np.cos(ph)
    thigh, shin, ankle_h = 0.245 * h, 0.245 * h, 0.04 * h
    legs = {}
    for s, sign in (("L", 1.0), ("R", -1.0)):
        alpha = (a * 0.32 * sign * sin)[:, None]
        beta = (a * (0.08 + 0.7 * np.maximum(0.0, sign * cos)))[:, None]
        hip = at(0.53, 0, sign * 0.052 * bw)
        knee = hip + thigh * (np.sin(alpha) * fwd - np.cos(alpha) * up)
        ankle = knee + shin * (np.sin(alpha - beta) * fwd - np.cos(alpha - beta) * up)
        legs[s] = (hip, knee, ankle)
    drop = np.minimum(legs["L"][2][:, 2], legs["R"][2][:, 2])[:, None] - ankle_h  # lower foot on the ground
    for s in "LR":
        hip, knee, ankle = (p - up * drop for p in legs[s])
        put(f"hip_{s}", hip, 0.048 * h * bw)
        put(f"knee_{s}", knee, 0.034 * h)
        put(f"knee2_{s}", knee, 0.033 * h)
        put(f"ankle_{s}", ankle, 0.024 * h)
        put(f"heel_{s}", ankle - 0.02 * h * fwd - 0.018 * h * up, 0.022 * h)
        put(f"toe_{s}", ankle + 0.085 * h * fwd - 0.02 * h * up, 0.02 * h)
    lift = lambda p: p - up * drop  # noqa: E731
    eps = 0.09
    for s, sign in (("L", 1.0), ("R", -1.0)):
        gamma = (-a * 0.35 * sign * sin)[:, None]
        delta = (0.15 + 0.35 * a)[:, None]
        side = sign * lft
        shoulder = lift(at(0.805, 0, sign * 0.105 * bw))
        d1 = np.cos(eps) * (np.sin(gamma) * fwd - np.cos(gamma) * up) + np.sin(eps) * side
        d2 = np.cos(eps) * (np.sin(gamma + delta) * fwd - np.cos(gamma + delta) * up) + np.sin(eps) * side
        elbow = shoulder + 0.17 * h * d1
        wrist = elbow + 0.15 * h * d2
        put(f"shoulder_{s}", shoulder, 0.031 * h * bw)
        put(f"elbow_{s}", elbow, 0.025 * h)
        put(f"elbow2_{s}", elbow, 0.023 * h)
        put(f"wrist_{s}", wrist, 0.019 * h)
        put(f"hand_{s}", wrist + 0.035 * h * d2, 0.022 * h)
    put("cranium", lift(at(0.944)), 0.047 * h)
    for s, sign in (("L", 1.0), ("R", -1.0)):
        put(f"eye_{s}", lift(at(0.929, 0.04, sign * 0.017)), 0.0052 * h)
    put("jaw", lift(at(0.895, 0.012)), 0.04 * h)
    put("neck", lift(at(0.855)), 0.03 * h)
    put("hair", lift(at(0.951, -0.012)), 0.049 * h)
    put("hair_back", lift(at(0.912, -0.022)), 0.038 * h)
    put("fringe", lift(at(0.962, 0.014)), 0.034 * h)
    put("hair_top", lift(at(0.93, -0.03)), 0.045 * h)
    put("hair_low", lift(at(0.82, -0.045)), 0.042 * h)
    put("hat", lift(at(0.958, -0.004)), 0.05 * h)
    for name, z, lat in (("bag_ul", 0.78, 1), ("bag_ur", 0.78, -1), ("bag_ll", 0.63, 1), ("bag_lr", 0.63, -1)):
        put(name, lift(at(z, -0.078, lat * 0.06)), 0.035 * h)
    rings = np.array(RINGS)  # R x 4
    ring_z = rings[None, :, 0, None] * h[:, None] - drop[:, None]  # N x R x 1
    ring_centre = base[:, None] + up * ring_z + fwd[:, None] * (rings[None, :, 3, None] * h[:, None])
    lateral_scale = np.where(np.arange(len(RINGS)) >= _J, 1.0, bw)  # the jacket strip keeps its width
    ring_axes = np.stack([rings[None, :, 1] * h * lateral_scale, rings[None, :, 2] * h * bw], -1)
    centres = np.stack([c[n] for n in SPHERES], 1)
    radii = np.stack([r[n] for n in SPHERES], 1)
    return Body(centres, radii, ring_centre, ring_axes, lft, fwd, rows)


# --------------------------------------------------------------------------------------------
# People in one view


def _outline_points(camera: Camera, centres: np.ndarray, radii: np.ndarray, ring_pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Flat outline points per person (N x (S*12 + R*K) x 2 pixels) and their depths (same minus the 2)."""
    uv, depth = project(camera, centres)  # N x S x 2, N x S
    z = np.where(depth > 1e-6, depth, 1e-6)
    rad = np.stack([camera.K[0, 0] * radii / z, camera.K[1, 1] * radii / z], -1)  # N x S x 2
    circ = uv[:, :, None] + rad[:, :, None] * CIRCLE  # N x S x 12 x 2
    ruv, rdepth = project(camera, ring_pts)  # N x R x K x 2
    N, S = radii.shape
    R, K = ring_pts.shape[1:3]
    pts = np.concatenate([circ.reshape(N, S * len(CIRCLE), 2), ruv.reshape(N, R * K, 2)], 1)
    depths = np.concatenate([np.repeat(depth, len(CIRCLE), axis=1), rdepth.reshape(N, R * K)], 1)
    return pts, depths


def _point_used(table: PartTable, rows: np.ndarray) -> np.ndarray:
    """N x (S*12 + R*K) bool: the outline point belongs to an enabled part of the person."""
    return np.concatenate([np.repeat(table.sphere_used[rows], len(CIRCLE), 1), np.repeat(table.ring_used[rows], RING_POINTS, 1)], 1)


def amodal_boxes(body: Body, table: PartTable, camera: Camera) -> tuple[np.ndarray, np.ndarray]:
    """(xmin, ymin, xmax, ymax) N x 4 of each whole projected body in ``camera`` pixels, and
    N bool: every point of the body is at least PERSON_NEAR in front of the camera."""
    pts, depths = _outline_points(camera, body.centres, body.radii, body.ring_points())
    used = _point_used(table, body.rows)
    big = np.where(used[..., None], pts, np.inf)
    small = np.where(used[..., None], pts, -np.inf)
    boxes = np.concatenate([big.min(1), small.max(1)], 1)
    return boxes, np.where(used, depths, np.inf).min(1) > PERSON_NEAR


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-9)


def _part_axes(body: Body) -> np.ndarray:
    """N x NPART x 3 unit axes (zero for round parts)."""
    N = len(body.rows)
    out = np.zeros((N, len(PARTS), 3))
    for k, ax in enumerate(_AXES):
        if ax == "z":
            out[:, k, 2] = 1.0
        elif ax is not None:
            out[:, k] = _unit(body.centres[:, _SPHERE[ax[1]]] - body.centres[:, _SPHERE[ax[0]]])
    return out


def _perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return _unit(v - (v * axis).sum(-1, keepdims=True) * axis)


def part_shading(body: Body, camera: Camera, lighting: Lighting, part_centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lambert factors of each part's base (surface facing the camera) and highlight (turned
    towards the sun), N x NPART each, and the highlight offset direction per person (N x 3)."""
    sun = lighting.sun
    view = _unit(camera.centre - part_centres)  # N x NPART x 3
    axes = _part_axes(body)
    n_base = _perpendicular(view, axes)
    s_perp = _unit(sun - (view * sun).sum(-1, keepdims=True) * view)
    n_high = _perpendicular(_unit(n_base + 1.2 * _perpendicular(s_perp, axes)), axes)
    amb, dif = lighting.ambient, lighting.diffuse
    base = amb + dif * 0.85 * np.maximum((n_base * sun).sum(-1), 0.0)
    high = amb + dif * np.maximum((n_high * sun).sum(-1), 0.0)
    person_view = _unit(camera.centre - body.centres[:, _SPHERE["neck"]])
    return base, high, _unit(sun - (person_view * sun).sum(-1, keepdims=True) * person_view)


def _fixed(pts: np.ndarray) -> np.ndarray:
    return np.round(np.clip(pts, -1e5, 1e5) * (1 << SHIFT)).astype(np.int32)


def _draw_shadows(body: Body, camera: Camera, lighting: Lighting, visible: np.ndarray, static: StaticLayer) -> np.ndarray:
    """The static image with the people's soft shadows composed in (H x W x 3 uint8)."""
    image = static.image.copy()
    if lighting.sun[2] <= 0.05 or not visible.any():
        return image
    H, W = camera.image_size
    mask = np.zeros((H, W), np.uint8)
    ring = np.column_stack([CIRCLE, np.zeros(len(CIRCLE))])
    sun = lighting.sun
    for group in SHADOW_GROUPS:
        idx = [_SPHERE[s] for s in group]
        c = body.centres[visible][:, idx]  # n x G x 3
        g = c - (c[..., 2:3] / sun[2]) * sun  # cast onto z=0
        pts3 = g[:, :, None] + body.radii[visible][:, idx, None, None] * ring  # n x G x 12 x 3
        uv, depth = project(camera, pts3.reshape(len(c), -1, 3))
        ok = depth.min(1) > NEAR
        for n in np.flatnonzero(ok):
            cv2.fillConvexPoly(mask, cv2.convexHull(_fixed(uv[n])), 255, cv2.LINE_AA, SHIFT)
    x, y, w, h = cv2.boundingRect(mask)
    if w == 0 or h == 0:
        return image
    pad = 3
    x0, y0, x1, y1 = max(x - pad, 0), max(y - pad, 0), min(x + w + pad, W), min(y + h + pad, H)
    m = cv2.GaussianBlur(mask[y0:y1, x0:x1].astype(np.float32) / 255.0, (0, 0), 1.0) * static.ground[y0:y1, x0:x1]
    m = np.maximum(m, static.shadow[y0:y1, x0:x1])
    region = static.lit[y0:y1, x0:x1] * (1 - static.shadow_strength * m[..., None]) + static.haze[y0:y1, x0:x1]
    image[y0:y1, x0:x1] = np.clip(region + 0.5, 0, 255).astype(np.uint8)
    return image


@dataclass(frozen=True)
class ViewResult:
    image: np.ndarray  # H x W x 3 uint8 BGR
    mask: np.ndarray  # H x W uint8, 255 where a person is visible
    visible_pixels: np.ndarray  # N, visible pixels of each person


def render_view(body: Body, table: PartTable, camera: Camera, static: StaticLayer, lighting: Lighting) -> ViewResult:
    """Draw the people of ``body`` over ``static`` as seen by ``camera`` (at the image size)."""
    H, W = camera.image_size
    N = len(body.rows)
    rings = body.ring_points()
    pts, depths = _outline_points(camera, body.centres, body.radii, rings)
    used = _point_used(table, body.rows)
    front = np.where(used, depths, np.inf).min(1) > PERSON_NEAR
    lo = np.where(used[..., None], pts, np.inf).min(1)
    hi = np.where(used[..., None], pts, -np.inf).max(1)
    drawn = front & (hi[:, 0] >= -0.5) & (hi[:, 1] >= -0.5) & (lo[:, 0] <= W - 0.5) & (lo[:, 1] <= H - 0.5)
    canvas = _draw_shadows(body, camera, lighting, drawn, static)
    base_image = canvas.copy()
    labels = np.zeros((H, W), np.int32)  # 0 = no person, k = the k-th drawn part
    lut_person, lut_depth = [-1], [np.inf]
    if drawn.any():
        centres_all = np.concatenate([body.centres, body.ring_centre], 1)
        part_c = np.einsum("ks,nsc->nkc", _MEMBERS, centres_all)  # N x NPART x 3
        _, part_depth = project(camera, part_c)
        order_depth = part_depth - _BIAS
        base, high, s_dir = part_shading(body, camera, lighting, part_c)
        alb = _bgr(table.albedo[body.rows]) * 255.0
        base_col, high_col = alb * base[..., None], alb * high[..., None]
        shift = 0.35 * body.radii[..., None] * s_dir[:, None]
        ring_shift = 0.35 * body.ring_axes.max(-1)[..., None] * s_dir[:, None]
        hpts, _ = _outline_points(camera, body.centres + shift, 0.6 * body.radii, body.ring_points(body.ring_centre + ring_shift, 0.6))
        fx = _fixed(pts)
        fh = _fixed(hpts)
        size = (hi - lo)[:, 1]  # N, pixel height
        _, pelvis_depth = project(camera, body.ring_centre[:, _P + 1])
        for n in np.flatnonzero(drawn)[np.argsort(-pelvis_depth[drawn], kind="stable")]:
            on = table.enabled[body.rows[n]]
            shaded = size[n] > 12  # highlights only where a person is more than ~12 px tall
            on = on & (~_DETAIL | (size[n] >= DETAIL_PIXELS))
            for k in np.argsort(-order_depth[n], kind="stable"):
                if not on[k]:
                    continue
                idx = PART_POINTS[k]
                poly = cv2.convexHull(fx[n, idx])
                cv2.fillConvexPoly(canvas, poly, base_col[n, k].tolist(), cv2.LINE_AA, SHIFT)
                if _DETAIL[k]:
                    continue
                if shaded:
                    cv2.fillConvexPoly(canvas, cv2.convexHull(fh[n, idx]), high_col[n, k].tolist(), cv2.LINE_AA, SHIFT)
                lut_person.append(n)
                lut_depth.append(part_depth[n, k])
                cv2.fillConvexPoly(labels, poly, len(lut_person) - 1, cv2.LINE_8, SHIFT)
    person_of = np.array(lut_person, np.int64)[labels]
    depth_of = np.array(lut_depth, np.float32)[labels]
    occluded = static.occluder_depth < cv2.erode(depth_of, np.ones((3, 3), np.uint8))
    np.copyto(canvas, base_image, where=occluded[..., None])
    visible = (labels > 0) & (depth_of < static.occluder_depth)
    counts = np.bincount(person_of[visible], minlength=N)[:N]
    return ViewResult(canvas, visible.astype(np.uint8) * 255, counts)


# --------------------------------------------------------------------------------------------
# Frames


@dataclass(frozen=True)
class RenderedFrame:
    images: list[np.ndarray]  # V x (H x W x 3 uint8 BGR)
    masks: list[np.ndarray]  # V x (H x W uint8)
    annotation: FrameAnnotation


class FrameRenderer:
    """Renders the frames of a scene at ``image_size``; holds the per-camera static layers.

    Picklable and free of the scene's textures, so a process pool can hold one per worker.
    """

    def __init__(self, scene: Scene, image_size: tuple[int, int], supersample: int = 2) -> None:
        self.seed = scene.seed
        self.people = scene.people
        self.appearance = scene.appearance
        self.lighting = scene.lighting
        self.grid: WorldGrid = scene.rig.layout.grid
        self.cameras = list(scene.rig.cameras)
        self.draw_cameras = [c.resized(*image_size) for c in self.cameras]
        self.image_size = image_size
        self.table = part_table(scene.appearance)
        self.statics = [render_static(scene.solids, c, scene.lighting, supersample) for c in self.draw_cameras]
        H, W = image_size
        Hc, Wc = self.cameras[0].image_size
        self.min_pixels = max(1, math.ceil(MIN_VISIBLE_FULLRES_PIXELS * H * W / (Hc * Wc)))
        rng = np.random.default_rng([scene.seed, 10])
        self.exposure = rng.uniform(0.94, 1.06, len(self.cameras))

    @property
    def frames(self) -> list[int]:
        return [p.frame for p in self.people]

    def render(self, k: int) -> RenderedFrame:
        """Frame ``self.people[k]``: images, masks and its annotation (boxes at calibration size)."""
        people = self.people[k]
        body = pose_bodies(people, self.appearance)
        rng = np.random.default_rng([self.seed, 9, people.frame])
        gain = rng.uniform(0.88, 1.1)
        tint = rng.uniform(0.97, 1.03, 3)
        V, N = len(self.cameras), len(people)
        boxes = np.full((N, V, 4), np.nan)
        images, masks = [], []
        for v, (cam, draw, static) in enumerate(zip(self.cameras, self.draw_cameras, self.statics)):
            out = render_view(body, self.table, draw, static, self.lighting)
            g = gain * self.exposure[v] * rng.uniform(0.98, 1.02) * tint  # per channel (B, G, R)
            table = np.clip(np.arange(256)[:, None] * g + 0.5, 0, 255).astype(np.uint8)[None]  # 1 x 256 x 3
            images.append(cv2.LUT(out.image, table))
            masks.append(out.mask)
            amodal, front = amodal_boxes(body, self.table, cam)
            seen = front & (out.visible_pixels >= self.min_pixels)
            boxes[seen, v] = amodal[seen]
        ids = self.grid.position_id_from_world(people.xy)
        xy = self.grid.world_from_position_id(ids).reshape(N, 2)
        annotation = FrameAnnotation(people.frame, people.person_id.copy(), ids, xy, boxes)
        return RenderedFrame(images, masks, annotation)
