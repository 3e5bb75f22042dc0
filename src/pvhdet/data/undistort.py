"""Removing lens distortion from what a camera stored: images, masks and pixel positions.

Convention (the new camera matrix): the undistorted image keeps the calibration's ``K``
(``K_new = K``, OpenCV's ``cv2.undistort`` default, and what Wildtrack's own undistorted frames
do: their ``intrinsic_zero`` matrices equal the ``intrinsic_original`` ones). So the pinhole
camera ``K [R | t]`` holds for the undistorted image at the same size, and every model and
geometry function keeps working on pinhole cameras. Border pixels with no source (barrel
distortion pulls the corners in) are black (zero), like ``cv2.undistort``'s; the network treats
them as image content, as the released undistorted Wildtrack frames do.

Images may be stored at any scale of the calibration size: the maps are built for the camera
resized to the stored size (the coefficients act on normalized coordinates and do not change),
once per camera and size, with ``cv2.initUndistortRectifyMap``; every image is then one
``cv2.remap``. Cameras without distortion pass images through untouched (no copy). The way back
(:meth:`Undistorter.distort`, for masks computed on undistorted images and stored in raw pixels)
samples the undistorted image at each raw pixel's undistorted position.
"""

from __future__ import annotations

import cv2
import numpy as np

from pvhdet.geometry import Camera


def undistortion_maps(camera: Camera, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """``(map_x, map_y)``, float32 H x W: undistorted pixel ``(u, v)`` of ``camera``'s images
    stored at ``size`` = (H, W) reads raw pixel ``(map_x[v, u], map_y[v, u])``."""
    cam = camera.resized(*size)
    H, W = size
    return cv2.initUndistortRectifyMap(cam.K, cam.dist, None, cam.K, (W, H), cv2.CV_32FC1)


def distortion_maps(camera: Camera, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """``(map_x, map_y)``, float32 H x W: raw pixel ``(u, v)`` of ``camera``'s images stored at
    ``size`` = (H, W) reads undistorted pixel ``(map_x[v, u], map_y[v, u])`` (the inverse of
    :func:`undistortion_maps`)."""
    H, W = size
    u, v = np.meshgrid(np.arange(W, dtype=np.float64), np.arange(H, dtype=np.float64))
    undistorted = undistort_pixels(camera.resized(*size), np.stack([u.ravel(), v.ravel()], axis=1))  # HW x 2
    return undistorted[:, 0].reshape(H, W).astype(np.float32), undistorted[:, 1].reshape(H, W).astype(np.float32)


def undistort_pixels(camera: Camera, uv: np.ndarray) -> np.ndarray:
    """Raw pixels N x 2 of ``camera`` (at its ``image_size``) -> the same points in the undistorted
    image, N x 2 (NaN rows stay NaN)."""
    uv = np.asarray(uv, np.float64).reshape(-1, 2)
    out = np.full_like(uv, np.nan)
    ok = np.isfinite(uv).all(axis=1)
    if ok.any():
        # the iterative inverse, run to convergence (the default 5 iterations leave pixels of error
        # in the corners of a strongly distorted wide-angle image)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 200, 1e-10)
        out[ok] = cv2.undistortPoints(uv[ok, None, :], camera.K, camera.dist, R=None, P=camera.K, criteria=criteria).reshape(-1, 2)
    return out


def undistort_boxes(camera: Camera, boxes: np.ndarray) -> np.ndarray:
    """Boxes N x 4 ``(xmin, ymin, xmax, ymax)`` in raw pixels of ``camera`` -> boxes in the
    undistorted image, N x 4 (NaN = not visible stays NaN). The foot (bottom centre, the point the
    targets and data-check use) is undistorted exactly and stays the bottom centre; the box is
    widened symmetrically about it and raised to cover the undistorted corners and edge midpoints."""
    if not camera.distorted or len(boxes) == 0:
        return boxes
    x0, y0, x1, y1 = np.asarray(boxes, np.float64).T
    xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
    pts = np.stack([(xm, y1), (x0, y0), (x1, y0), (x0, y1), (x1, y1), (xm, y0), (x0, ym), (x1, ym)], axis=1)  # 2 x 8 x N
    und = undistort_pixels(camera, pts.transpose(2, 1, 0).reshape(-1, 2)).reshape(-1, 8, 2)  # N x 8 x 2, [:, 0] the foot
    foot_u, foot_v = und[:, 0, 0], und[:, 0, 1]
    half = np.abs(und[..., 0] - foot_u[:, None]).max(axis=1)
    return np.stack([foot_u - half, und[..., 1].min(axis=1), foot_u + half, foot_v], axis=1)


def max_displacement(camera: Camera, step: int = 16) -> float:
    """The largest distance, in calibration pixels, between a raw pixel and where undistortion
    puts it, over a ``step``-pixel lattice of the image (0 for a camera without distortion)."""
    if not camera.distorted:
        return 0.0
    H, W = camera.image_size
    u, v = np.meshgrid(np.arange(0, W, step, dtype=np.float64), np.arange(0, H, step, dtype=np.float64))
    raw = np.stack([u.ravel(), v.ravel()], axis=1)
    return float(np.linalg.norm(undistort_pixels(camera, raw) - raw, axis=1).max())


class Undistorter:
    """Undistorts the images (and masks) of a rig's cameras, view by view, with maps built once
    per camera and stored image size."""

    def __init__(self, cameras: list[Camera]) -> None:
        self.cameras = list(cameras)
        self._maps: dict[tuple[int, tuple[int, int]], tuple[np.ndarray, np.ndarray]] = {}
        self._inverse_maps: dict[tuple[int, tuple[int, int]], tuple[np.ndarray, np.ndarray]] = {}

    @property
    def active(self) -> bool:
        """Whether any camera has distortion (else every call returns its input)."""
        return any(c.distorted for c in self.cameras)

    def image(self, view: int, image: np.ndarray, interpolation: int = cv2.INTER_LINEAR) -> np.ndarray:
        """``image`` (H x W or H x W x C, any dtype OpenCV remaps, at a scale of the calibration
        size) of camera ``view`` undistorted, same shape and dtype."""
        camera = self.cameras[view]
        if not camera.distorted:
            return image
        key = (view, tuple(image.shape[:2]))
        if key not in self._maps:
            self._maps[key] = undistortion_maps(camera, key[1])
        map_x, map_y = self._maps[key]
        return cv2.remap(image, map_x, map_y, interpolation, borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def distort(self, view: int, image: np.ndarray, interpolation: int = cv2.INTER_LINEAR) -> np.ndarray:
        """The inverse of :meth:`image`: an undistorted ``image`` of camera ``view`` in the raw
        pixels of the same size (raw pixels whose undistorted position is outside it are zero)."""
        camera = self.cameras[view]
        if not camera.distorted:
            return image
        key = (view, tuple(image.shape[:2]))
        if key not in self._inverse_maps:
            self._inverse_maps[key] = distortion_maps(camera, key[1])
        map_x, map_y = self._inverse_maps[key]
        return cv2.remap(image, map_x, map_y, interpolation, borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def mask(self, view: int, mask: np.ndarray) -> np.ndarray:
        """A float H x W mask of camera ``view`` undistorted (bilinear: values stay in [0, 1])."""
        return self.image(view, mask)
