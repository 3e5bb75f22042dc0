"""The people of one frame in one view: outlines, shading, shadows, occlusion, masks and boxes.

Each body part is the convex hull of the projected outlines of its spheres (circles) and
rings (ellipses), filled with ``cv2.fillConvexPoly`` far-to-near (painter's algorithm) in a
Lambert-shaded base colour plus a highlight towards the sun. The same polygons fill a label
buffer; a person pixel is visible where its part is nearer than the static occluders, which
gives exact occlusion-aware instance masks. Clothing patterns (:mod:`.patterns`) are drawn
on the visible person pixels only, so they never change a mask. Shadows of people are soft blobs cast
along the sun onto the ground; a person the sun does not reach (``sunlit``) gets the sky's light only.

Annotation boxes (:func:`amodal_boxes`) are the extent of the full (amodal) projected body:
``ymax`` is the sole of the lower foot, ``ymin`` the top of the head.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.geometry import Camera
from pvhdet.simulator.body import (
    CIRCLE,
    PART_AXES,
    PART_BIAS,
    PART_DETAIL,
    PART_MEMBERS,
    PART_POINTS,
    PARTS,
    PELVIS,
    RING_POINTS,
    SHADOW_GROUPS,
    SPHERE_INDEX,
    Body,
    PartTable,
)
from pvhdet.simulator.patterns import paint_patterns
from pvhdet.simulator.raster import NEAR, SHIFT, bgr, project
from pvhdet.simulator.static import StaticLayer
from pvhdet.simulator.world import Lighting

PERSON_NEAR = 0.3  # metres: people with any part nearer than this to a camera are not drawn there
DETAIL_PIXELS = 40  # people at least this tall (pixels) get detail parts (eyes)
HIGHLIGHT_PIXELS = 12  # people taller than this (pixels) get highlights
HIGHLIGHT_SHIFT = 0.35  # a highlight's offset towards the sun, times the sphere radius / ring half-axis
HIGHLIGHT_SCALE = 0.6  # a highlight's size, times its sphere or ring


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
    for k, ax in enumerate(PART_AXES):
        if ax == "z":
            out[:, k, 2] = 1.0
        elif ax is not None:
            out[:, k] = _unit(body.centres[:, SPHERE_INDEX[ax[1]]] - body.centres[:, SPHERE_INDEX[ax[0]]])
    return out


def _perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    return _unit(v - (v * axis).sum(-1, keepdims=True) * axis)


def part_shading(
    body: Body, camera: Camera, lighting: Lighting, part_centres: np.ndarray, sunlit: np.ndarray | float = 1.0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """RGB light of each part's base (surface facing the camera) and highlight (turned towards
    the sun), N x NPART x 3 each, and the highlight offset direction per person (N x 3);
    ``sunlit`` (N, or one for all) scales each person's direct light."""
    sun = lighting.sun
    view = _unit(camera.centre - part_centres)  # N x NPART x 3
    axes = _part_axes(body)
    n_base = _perpendicular(view, axes)
    s_perp = _unit(sun - (view * sun).sum(-1, keepdims=True) * view)
    n_high = _perpendicular(_unit(n_base + 1.2 * _perpendicular(s_perp, axes)), axes)
    dif, lit = lighting.diffuse, np.asarray(sunlit, float).reshape(-1, 1)
    base = lighting.light(dif * 0.85 * np.maximum((n_base * sun).sum(-1), 0.0) * lit)
    high = lighting.light(dif * np.maximum((n_high * sun).sum(-1), 0.0) * lit)
    person_view = _unit(camera.centre - body.centres[:, SPHERE_INDEX["neck"]])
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
        idx = [SPHERE_INDEX[s] for s in group]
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


def _paint_patterns(
    canvas: np.ndarray, labels: np.ndarray, person: np.ndarray, part: np.ndarray, body: Body, table: PartTable, camera: Camera, alb: np.ndarray
) -> None:
    """The clothing patterns of the drawn parts (label ``l`` >= 1 is part ``part[l - 1]`` of
    person ``person[l - 1]``), anchored at each person's projected neck and scaled by its depth."""
    neck_uv, neck_depth = project(camera, body.centres[:, SPHERE_INDEX["neck"]])  # N x 2, N
    metre_px = camera.K[1, 1] / np.maximum(neck_depth, 1e-6)  # N pixels per metre at the person
    rows = body.rows[person]
    pad = lambda a: np.concatenate([np.zeros((1, *a.shape[1:]), a.dtype), a])  # label 0: no pattern
    paint_patterns(
        canvas,
        labels,
        pad(table.pattern[rows, part]),
        pad(alb[person, part]),
        pad(bgr(table.pattern_colour[rows, part]) * 255.0),
        pad(table.pattern_scale[rows, part] * metre_px[person]),
        pad(neck_uv[person]),
    )


@dataclass(frozen=True)
class ViewResult:
    """The people of one frame drawn in one view."""

    image: np.ndarray  # H x W x 3 uint8 BGR
    mask: np.ndarray  # H x W uint8, 255 where a person is visible
    visible_pixels: np.ndarray  # N, visible pixels of each person


def render_view(
    body: Body, table: PartTable, camera: Camera, static: StaticLayer, lighting: Lighting, sunlit: np.ndarray | float = 1.0
) -> ViewResult:
    """Draw the people of ``body`` over ``static`` as seen by ``camera`` (at the image size);
    ``sunlit`` (N in [0, 1], or one for all) is the share of each person the sun reaches."""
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
    lut_person, lut_part, lut_depth = [-1], [0], [np.inf]
    if drawn.any():
        centres_all = np.concatenate([body.centres, body.ring_centre], 1)
        part_c = np.einsum("ks,nsc->nkc", PART_MEMBERS, centres_all)  # N x NPART x 3
        _, part_depth = project(camera, part_c)
        order_depth = part_depth - PART_BIAS
        base, high, s_dir = part_shading(body, camera, lighting, part_c, sunlit)
        alb = bgr(table.albedo[body.rows]) * 255.0
        base_col, high_col = alb * bgr(base), alb * bgr(high)
        shift = HIGHLIGHT_SHIFT * body.radii[..., None] * s_dir[:, None]
        ring_shift = HIGHLIGHT_SHIFT * body.ring_axes.max(-1)[..., None] * s_dir[:, None]
        hpts, _ = _outline_points(
            camera, body.centres + shift, HIGHLIGHT_SCALE * body.radii, body.ring_points(body.ring_centre + ring_shift, HIGHLIGHT_SCALE)
        )
        fx = _fixed(pts)
        fh = _fixed(hpts)
        size = (hi - lo)[:, 1]  # N, pixel height
        _, pelvis_depth = project(camera, body.ring_centre[:, PELVIS[1]])  # people are drawn far-to-near by their hip ring's depth
        for n in np.flatnonzero(drawn)[np.argsort(-pelvis_depth[drawn], kind="stable")]:
            on = table.enabled[body.rows[n]]
            shaded = size[n] > HIGHLIGHT_PIXELS
            on = on & (~PART_DETAIL | (size[n] >= DETAIL_PIXELS))
            for k in np.argsort(-order_depth[n], kind="stable"):
                if not on[k]:
                    continue
                idx = PART_POINTS[k]
                poly = cv2.convexHull(fx[n, idx])
                cv2.fillConvexPoly(canvas, poly, base_col[n, k].tolist(), cv2.LINE_AA, SHIFT)
                if PART_DETAIL[k]:
                    continue
                if shaded:
                    cv2.fillConvexPoly(canvas, cv2.convexHull(fh[n, idx]), high_col[n, k].tolist(), cv2.LINE_AA, SHIFT)
                lut_person.append(n)
                lut_part.append(k)
                lut_depth.append(part_depth[n, k])
                cv2.fillConvexPoly(labels, poly, len(lut_person) - 1, cv2.LINE_8, SHIFT)
    person_of = np.array(lut_person, np.int64)[labels]
    depth_of = np.array(lut_depth, np.float32)[labels]
    visible = (labels > 0) & (depth_of < static.occluder_depth)
    if drawn.any() and table.pattern[body.rows].any():  # inside the silhouettes only
        _paint_patterns(canvas, np.where(visible, labels, 0), np.array(lut_person[1:]), np.array(lut_part[1:], np.int64), body, table, camera, alb)
    occluded = static.occluder_depth < cv2.erode(depth_of, np.ones((3, 3), np.uint8))
    np.copyto(canvas, base_image, where=occluded[..., None])
    counts = np.bincount(person_of[visible], minlength=N)[:N]
    return ViewResult(canvas, visible.astype(np.uint8) * 255, counts)
