"""The conventions both render layers share: numpy projection to pixels, near clipping, fixed-point polygons, BGR order.

Pixel convention: OpenCV's (pixel centres at integers); images are drawn with
``Camera.resized`` cameras, which carry the exact half-pixel scaling.
"""

from __future__ import annotations

import numpy as np

from pvhdet.geometry import Camera

NEAR = 0.05  # metres: static faces are clipped at this visible depth, shadow outlines nearer are not drawn
SHIFT = 4  # fixed-point bits of polygon coordinates (1/16 pixel)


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


def bgr(rgb: np.ndarray) -> np.ndarray:
    """The channels of ``rgb`` (... x 3) in OpenCV's BGR order (a view)."""
    return rgb[..., ::-1]
