"""The static world's geometry: convex planar faces, convex solids and the primitives built from them.

A :class:`Solid` is the convex hull of its points, its coplanar hull facets merged into convex
:class:`Face` polygons; boxes, prisms (cylinders) and blobs (bumpy ellipsoids) are the
primitives the occluders, buildings and ground are made of; :class:`ShadowCasters` tests which
points the sun reaches past them. World coordinates in metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull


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


def convex_solid(points: np.ndarray, albedo: np.ndarray, textures: dict[int, tuple[np.ndarray, float]] | None = None, shadow: bool = True) -> Solid:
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
    pts = np.concatenate(
        [
            np.column_stack([centre_xy[0] + radius * ring[:, 0], centre_xy[1] + radius * ring[:, 1], np.full(sides, z0)]),
            np.column_stack([centre_xy[0] + top * ring[:, 0], centre_xy[1] + top * ring[:, 1], np.full(sides, z1)]),
        ]
    )
    return convex_solid(pts, np.asarray(albedo, float))


def blob(centre, radii, albedo, rng: np.random.Generator, points: int = 40) -> Solid:
    """A bumpy ellipsoid (bush, tree crown): the hull of jittered points on an ellipsoid."""
    d = rng.normal(size=(points, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    pts = np.asarray(centre) + d * np.asarray(radii) * rng.uniform(0.85, 1.0, (points, 1))
    return convex_solid(pts, np.asarray(albedo, float))


@dataclass(frozen=True)
class ShadowCasters:
    """The face planes of the shadow-casting solids, for testing which points the sun reaches.

    ``normal[f] . x <= offset[f]`` inside solid ``owner[f]`` (an index into the solids it was
    built from); a point is in a solid's shadow when its ray towards the sun passes through the
    solid (the intersection of the half-spaces of its faces).
    """

    normal: np.ndarray  # F x 3 outward unit normals
    offset: np.ndarray  # F
    owner: np.ndarray  # F solid index
    starts: np.ndarray  # first plane of each caster (F is sorted by owner)

    @classmethod
    def of(cls, solids: list[Solid]) -> ShadowCasters:
        normal, offset, owner = [], [], []
        for i, solid in enumerate(solids):
            if solid.shadow:
                for f in solid.faces:
                    normal.append(f.normal)
                    offset.append(f.normal @ f.vertices[0])
                    owner.append(i)
        owner = np.array(owner, np.int64)
        starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]]) if len(owner) else np.zeros(0, np.int64)
        return cls(np.array(normal).reshape(-1, 3), np.array(offset), owner, starts)

    def sunlit(self, points: np.ndarray, sun: np.ndarray, exclude: int | None = None) -> np.ndarray:
        """M bool: the ray from each point (M x 3) towards ``sun`` (unit) leaves every caster
        untouched (solid ``exclude``, e.g. the point's own, is not tested)."""
        points = np.asarray(points, float).reshape(-1, 3)
        if len(self.owner) == 0:
            return np.ones(len(points), bool)
        along = self.normal @ sun  # F: > 0 leaves through the plane, < 0 enters
        gap = self.offset[None] - points @ self.normal.T  # M x F: >= 0 on the inner side
        with np.errstate(divide="ignore", invalid="ignore"):
            t = gap / along[None]
        enter = np.where(along[None] < 0, t, np.where(gap < 0, np.inf, -np.inf))  # outside a plane it does not enter: never inside
        leave = np.where(along[None] > 0, t, np.inf)
        t_in = np.maximum.reduceat(enter, self.starts, axis=1)  # M x casters
        t_out = np.minimum.reduceat(leave, self.starts, axis=1)
        hit = np.maximum(t_in, 1e-6) < t_out
        if exclude is not None:
            hit[:, self.owner[self.starts] == exclude] = False
        return ~hit.any(1)
