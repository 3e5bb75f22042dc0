"""Pinhole cameras ``pixel = (K [R | t] X)[:2] / (K [R | t] X)[2]``.

Pixel convention (OpenCV): pixel ``(u, v)`` has its centre at integer coordinates, so an
image of width ``W`` spans ``u`` in ``[-0.5, W - 0.5]``. Resizing an image by ``s`` maps
``u -> (u + 0.5) * s - 0.5``; cropping at ``(x0, y0)`` maps ``u -> u - x0``.
:func:`resized_T_image` and :func:`cropped_T_image` are exactly these maps, so a resized/cropped camera projects a world point
to where the resized/cropped image shows it.

``depth_sign`` is +1 when visible points have positive camera z (Wildtrack) and -1 when the
calibration puts them at negative z (MultiviewX); validity tests use ``depth_sign * z > 0``.

Lens distortion: ``dist`` holds OpenCV's distortion coefficients ``(k1, k2, p1, p2[, k3[, k4, k5,
k6[, s1..s4[, tx, ty]]]])`` of the raw images the camera takes. Everything here is the pinhole
model: :meth:`Camera.project` is the projection into the *undistorted* image, the raw image
remapped so that the same ``K`` holds without distortion (:mod:`pvhdet.data.undistort`). The
coefficients act on normalized coordinates, so resizing and cropping keep them.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import torch


def resized_T_image(sx: float, sy: float) -> np.ndarray:
    """3 x 3 pixel map of resizing an image by ``(sx, sy)``: ``u -> (u + 0.5) sx - 0.5``.
    The intrinsics of the resized image are ``resized_T_image(sx, sy) @ K``."""
    return np.array([[sx, 0.0, 0.5 * sx - 0.5], [0.0, sy, 0.5 * sy - 0.5], [0.0, 0.0, 1.0]])


def cropped_T_image(x0: float, y0: float) -> np.ndarray:
    """3 x 3 pixel map of cropping at top-left ``(x0, y0)`` (negative = padding): ``u -> u - x0``."""
    return np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])


def stack_projections(K: torch.Tensor, cam_T_world: torch.Tensor) -> torch.Tensor:
    """``pix_T_world = K @ cam_T_world``. K: ... x 3 x 3, cam_T_world: ... x 3 x 4 -> ... x 3 x 4."""
    return K @ cam_T_world


def project_points(pix_T_world: torch.Tensor, xyz: torch.Tensor, eps: float = 1e-6) -> tuple[torch.Tensor, torch.Tensor]:
    """Project world points into pixels.

    pix_T_world: ... x 3 x 4; xyz: ... x N x 3 (same leading shape, or broadcastable).
    Returns ``uv`` (... x N x 2) and the homogeneous depth ``w`` (... x N), i.e. the camera z
    scaled by K's last row (= camera z for a standard K). Points with ``|w| < eps`` get
    non-finite-free but meaningless uv; callers mask them with their validity test.
    """
    R = pix_T_world[..., :3]  # ... x 3 x 3
    t = pix_T_world[..., 3]  # ... x 3
    h = xyz @ R.transpose(-1, -2) + t[..., None, :]  # ... x N x 3
    w = h[..., 2]
    safe = torch.where(w.abs() < eps, torch.full_like(w, eps), w)
    uv = h[..., :2] / safe[..., None]
    return uv, w


DISTORTION_SIZES = (4, 5, 8, 12, 14)  # the coefficient counts OpenCV's distortion model takes


@dataclass(frozen=True)
class Camera:
    """One calibrated view. ``t`` is in metres; ``image_size`` is (H, W) of the images it describes."""

    name: str
    K: np.ndarray  # 3 x 3
    R: np.ndarray  # 3 x 3, cam_R_world
    t: np.ndarray  # 3, cam_t_world (metres)
    image_size: tuple[int, int]  # (H, W)
    depth_sign: int = 1
    dist: np.ndarray = field(default_factory=lambda: np.zeros(5))  # OpenCV distortion coefficients (4, 5, 8, 12 or 14)

    def __post_init__(self) -> None:
        object.__setattr__(self, "K", np.asarray(self.K, dtype=np.float64).reshape(3, 3))
        object.__setattr__(self, "R", np.asarray(self.R, dtype=np.float64).reshape(3, 3))
        object.__setattr__(self, "t", np.asarray(self.t, dtype=np.float64).reshape(3))
        object.__setattr__(self, "image_size", (int(self.image_size[0]), int(self.image_size[1])))
        object.__setattr__(self, "dist", np.asarray(self.dist, dtype=np.float64).reshape(-1))
        if self.dist.size not in DISTORTION_SIZES:
            raise ValueError(f"camera {self.name}: {self.dist.size} distortion coefficients, OpenCV takes {DISTORTION_SIZES}")
        if self.depth_sign not in (1, -1):
            raise ValueError(f"camera {self.name}: depth_sign must be +1 or -1, got {self.depth_sign}")

    @property
    def distorted(self) -> bool:
        """Whether the raw images of this camera have lens distortion (a non-zero coefficient)."""
        return bool(np.any(self.dist != 0))

    def undistorted(self) -> Camera:
        """The camera of the undistorted images: the same K, R, t, no distortion."""
        return replace(self, dist=np.zeros(5))

    @property
    def cam_T_world(self) -> np.ndarray:
        """3 x 4 extrinsic matrix [R | t]."""
        return np.concatenate([self.R, self.t[:, None]], axis=1)

    @property
    def pix_T_world(self) -> np.ndarray:
        """3 x 4 projection matrix K [R | t]."""
        return self.K @ self.cam_T_world

    @classmethod
    def look_at(cls, name: str, centre, target, focal: float, size: tuple[int, int], depth_sign: int = 1) -> Camera:
        """A pinhole camera at ``centre`` looking at ``target`` (world z up, no roll), square
        pixels of ``focal``, principal point at the centre of the H x W ``size`` image.
        ``depth_sign=-1`` gives the same pixels with visible points at negative camera z."""
        centre, target = np.asarray(centre, float), np.asarray(target, float)
        fwd = (target - centre) / np.linalg.norm(target - centre)
        right = np.cross(fwd, [0.0, 0.0, 1.0])
        right /= np.linalg.norm(right)
        cam_R_world = depth_sign * np.stack([right, np.cross(fwd, right), fwd])  # rows: camera x (right), y (down), z (forward)
        H, W = size
        K = np.array([[focal, 0.0, (W - 1) / 2], [0.0, focal, (H - 1) / 2], [0.0, 0.0, 1.0]])
        return cls(name=name, K=K, R=cam_R_world, t=-cam_R_world @ centre, image_size=size, depth_sign=depth_sign)

    @property
    def centre(self) -> np.ndarray:
        """Camera centre in world metres, ``-R^T t``."""
        return -self.R.T @ self.t

    def project(self, xyz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Project world points N x 3 -> (uv N x 2, visible-depth N); depth > 0 means in front.
        Pinhole: ``uv`` are pixels of the undistorted image (module docstring)."""
        uv, w = project_points(torch.from_numpy(self.pix_T_world), torch.from_numpy(np.asarray(xyz, np.float64)))
        return uv.numpy(), self.depth_sign * w.numpy()

    def resized(self, height: int, width: int) -> Camera:
        """The camera of this view's images resized to ``(height, width)``."""
        H, W = self.image_size
        return replace(self, K=resized_T_image(width / W, height / H) @ self.K, image_size=(height, width))

    def cropped(self, x0: float, y0: float, height: int, width: int) -> Camera:
        """The camera of the crop ``[y0:y0+height, x0:x0+width]`` of this view's images."""
        return replace(self, K=cropped_T_image(x0, y0) @ self.K, image_size=(height, width))
