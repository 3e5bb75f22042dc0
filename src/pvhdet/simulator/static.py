"""The static layer of one camera: sky, ground, occluders, buildings, their shadows and haze, rendered once.

Each textured face is one ``cv2.warpPerspective`` of its texture by the face plane's
homography; occluders and buildings are convex faces, back-face culled, with a per-pixel depth
test; the occluders' soft shadows fall on the ground, and distance haze blends to the horizon
colour. Given :class:`~pvhdet.simulator.solids.ShadowCasters` (domain randomization
``light_shadows``), a face whose centre the sun does not reach is lit by the sky only. The
layer is rendered at ``supersample`` x the image size and reduced with area
averaging (anti-aliasing); the per-pixel depth of the nearest occluding surface is kept
(min-pooled) for the people's occlusion test.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.geometry import Camera
from pvhdet.simulator.raster import NEAR, SHIFT, bgr
from pvhdet.simulator.solids import Face, ShadowCasters, Solid
from pvhdet.simulator.world import Lighting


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
    shadow_strength: np.ndarray  # 3 (BGR)


def shadow_strength(lighting: Lighting) -> np.ndarray:
    """Fraction of light a shadow removes from the ground, per channel (RGB): the shadow
    darkness times direct / (ambient + direct)."""
    direct = lighting.diffuse * max(lighting.sun[2], 0.0) * lighting.sun_colour
    return lighting.shadow_darkness * direct / (lighting.ambient * lighting.sky_light + direct)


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


def _face_colour(face: Face, camera: Camera, box, lighting: Lighting, sunlit: bool = True) -> np.ndarray:
    """Lambert-shaded RGB float32 colour of the face over ``box`` (texture warped by the plane
    homography); ``sunlit`` False: the sky's light only."""
    x0, y0, x1, y1 = box
    shade = lighting.light(lighting.diffuse * max(float(face.normal @ lighting.sun), 0.0) if sunlit else 0.0)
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
    return warped.astype(np.float32) * (shade / 255.0).astype(np.float32) * face.albedo.astype(np.float32)


def _sky(camera: Camera, lighting: Lighting) -> np.ndarray:
    """RGB float32 sky: horizon colour blending to the zenith colour with ray elevation."""
    up = _camera_rays(camera)[..., 2:3].astype(np.float32)
    t = np.clip(up / lighting.sky_height, 0, 1) ** lighting.sky_curve
    return (1 - t) * lighting.sky_horizon.astype(np.float32) + t * lighting.sky_top.astype(np.float32)


def _ground_shadow_polygon(points: np.ndarray, sun: np.ndarray) -> np.ndarray:
    """Convex hull (k x 3, on z=0) of ``points`` (N x 3, z >= 0) cast along ``sun`` onto the ground."""
    g = points[:, :2] - points[:, 2:3] / sun[2] * sun[:2]
    hull = cv2.convexHull(g.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    return np.column_stack([hull, np.zeros(len(hull))])


def render_static(solids: list[Solid], camera: Camera, lighting: Lighting, supersample: int = 2, casters: ShadowCasters | None = None) -> StaticLayer:
    """The static layer of ``camera`` (at its ``image_size``) for ``solids``.

    Faces that do not occlude (the ground) are painted in list order; occluding faces are
    depth-tested among themselves and always cover the ground (they stand on it). With
    ``casters`` (built from ``solids``), occluding faces in another solid's shadow get the sky's light only.
    """
    H, W = camera.image_size
    ss = supersample
    cam = camera.resized(H * ss, W * ss)
    colour = _sky(cam, lighting)
    ground_depth = np.full((H * ss, W * ss), np.inf, np.float32)
    occ = np.full((H * ss, W * ss), np.inf, np.float32)
    front = cam.centre
    for i, solid in enumerate(solids):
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
                sunlit = casters is None or bool(casters.sunlit(face.vertices.mean(0), lighting.sun, exclude=i)[0])
                colour[y0:y1, x0:x1][write] = _face_colour(face, cam, box, lighting, sunlit)[write]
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
    down = lambda a: cv2.resize(a, (W, H), interpolation=cv2.INTER_AREA)
    lit, haze, shadow_f, ground = (
        down(np.ascontiguousarray(bgr(lit))) * 255,
        down(np.ascontiguousarray(bgr(haze))) * 255,
        down(shadow_f),
        down(is_ground),
    )
    k = bgr(shadow_strength(lighting))
    image = np.clip(lit * (1 - k * shadow_f[..., None]) + haze + 0.5, 0, 255).astype(np.uint8)
    occ_min = occ.reshape(H, ss, W, ss).min(axis=(1, 3))
    return StaticLayer(image, lit.astype(np.float32), haze.astype(np.float32), shadow_f, ground, occ_min, k)
