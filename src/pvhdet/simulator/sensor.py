"""Each camera's image pipeline after rendering: optics, exposure and tone, sensor noise, compression.

:class:`Sensor` turns a rendered view into the stored image: defocus and motion blur and
vignetting (the optics), the frame's exposure, white balance and tone curve (one lookup table),
sensor noise, then JPEG compression (the image is still stored as PNG, with JPEG's artefacts).
Only images pass through it: silhouettes and boxes stay exact. Its per-camera settings are drawn
once per camera (:func:`sample_sensor`), its per-frame randomness (noise, motion blur) from
``(seed, component, frame, view)``; with every ``camera_*`` and ``light_exposure`` switch off
it is the base renderer's exposure lookup table alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from pvhdet.simulator.randomization import DomainRandomization, stream

# light_exposure and camera_*: the ranges each camera's settings are drawn from (uniform)
EXPOSURE = (0.8, 1.3)  # gain of the camera's exposure (the base renderer: 0.94 .. 1.06)
GAMMA = (0.8, 1.25)  # tone curve out = in ** gamma (on 0..1)
WHITE_BALANCE = 0.12  # each channel's gain within 1 +- this, then normalised to mean 1
DEFOCUS = (0.0, 0.9)  # Gaussian blur sigma, pixels (below 0.3: none)
MOTION_BLUR_P, MOTION_BLUR = 0.25, (2.0, 6.0)  # share of a camera's frames with motion blur, its length in pixels
VIGNETTING = (0.0, 0.45)  # brightness lost in the image corners
READ_NOISE = (0.5, 3.0)  # grey levels (of 255), standard deviation
SHOT_NOISE = (0.0, 0.12)  # variance per grey level
JPEG_QUALITY = (35, 95)


@dataclass(frozen=True)
class Sensor:
    """One camera's pipeline (see the module docstring); the defaults leave the image as the
    exposure table alone leaves it."""

    seed: int
    view: int
    exposure: float  # the camera's exposure gain (the caller's part of ``develop``'s gain)
    levels: np.ndarray  # 256 x 1: the tone curve's input levels (identity: 0..255)
    white_balance: np.ndarray  # 3 BGR gains
    defocus: float = 0.0  # Gaussian sigma, pixels
    motion_blur: bool = False  # whether frames may get motion blur
    vignette: np.ndarray | None = None  # H x W x 1 float32 gain
    read_noise: float = 0.0
    shot_noise: float = 0.0
    jpeg_quality: int | None = None

    def develop(self, image: np.ndarray, gain: np.ndarray, frame: int) -> np.ndarray:
        """The stored image of a rendered view (H x W x 3 uint8 BGR) of ``frame`` at the exposure
        ``gain`` (3, BGR: the frame's gain, this camera's ``exposure`` included), white-balanced."""
        if self.defocus >= 0.3:
            image = cv2.GaussianBlur(image, (0, 0), self.defocus)
        if self.motion_blur:
            r = stream(self.seed, "camera_blur", frame, self.view)
            if r.random() < MOTION_BLUR_P:
                image = cv2.filter2D(image, -1, _line_kernel(r.uniform(*MOTION_BLUR), r.uniform(0, math.pi)))
        if self.vignette is not None:
            image = np.clip(image * self.vignette + 0.5, 0, 255).astype(np.uint8)
        table = np.clip(self.levels * (gain * self.white_balance) + 0.5, 0, 255).astype(np.uint8)[None]  # 1 x 256 x 3
        image = cv2.LUT(image, table)
        if self.read_noise > 0:
            r = stream(self.seed, "camera_noise", frame, self.view)
            sigma = np.sqrt(self.read_noise**2 + self.shot_noise * np.arange(256, dtype=np.float32))  # per grey level
            image = np.clip(image + r.standard_normal(image.shape, np.float32) * sigma[image] + 0.5, 0, 255).astype(np.uint8)
        if self.jpeg_quality is not None:
            ok, jpg = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, self.jpeg_quality])
            if not ok:
                raise RuntimeError("JPEG encoding failed")
            image = cv2.imdecode(jpg, cv2.IMREAD_COLOR)
        return image


def _line_kernel(length: float, angle: float) -> np.ndarray:
    """A normalised motion-blur kernel: a line ``length`` pixels long at ``angle`` (radians)."""
    k = int(math.ceil(length)) | 1
    kernel = np.zeros((k, k), np.float32)
    c = k // 2
    dx, dy = 0.5 * length * math.cos(angle), 0.5 * length * math.sin(angle)
    cv2.line(kernel, (round(c - dx), round(c - dy)), (round(c + dx), round(c + dy)), 1.0, 1, cv2.LINE_AA)
    return kernel / kernel.sum()


def _vignette(image_size: tuple[int, int], strength: float) -> np.ndarray:
    """H x W x 1 float32 gain: 1 at the centre, 1 - strength in the corners (a cos^4-like falloff)."""
    H, W = image_size
    y, x = np.meshgrid(np.linspace(-1, 1, H, dtype=np.float32), np.linspace(-1, 1, W, dtype=np.float32), indexing="ij")
    r2 = (x * x + y * y) / 2.0  # 0 at the centre, 1 in the corners
    return (1.0 - strength * r2**1.5)[..., None].astype(np.float32)


def sample_sensor(seed: int, view: int, exposure: float, image_size: tuple[int, int], randomize: DomainRandomization) -> Sensor:
    """Camera ``view``'s pipeline: the base renderer's ``exposure``, and what each switch of
    ``randomize`` adds, drawn from its stream of ``(seed, view)``."""
    levels = np.arange(256)[:, None]
    white_balance = np.ones(3)
    options = {}
    if randomize.light_exposure:
        r = stream(seed, "light_exposure", view)
        exposure = r.uniform(*EXPOSURE)
        levels = 255.0 * (np.arange(256)[:, None] / 255.0) ** r.uniform(*GAMMA)
    if randomize.camera_white_balance:
        g = 1.0 + stream(seed, "camera_white_balance", view).uniform(-WHITE_BALANCE, WHITE_BALANCE, 3)
        white_balance = g / g.mean()
    if randomize.camera_blur:
        options.update(defocus=stream(seed, "camera_blur", view).uniform(*DEFOCUS), motion_blur=True)
    if randomize.camera_vignetting:
        options.update(vignette=_vignette(image_size, stream(seed, "camera_vignetting", view).uniform(*VIGNETTING)))
    if randomize.camera_noise:
        r = stream(seed, "camera_noise", view)
        options.update(read_noise=r.uniform(*READ_NOISE), shot_noise=r.uniform(*SHOT_NOISE))
    if randomize.camera_jpeg:
        options.update(jpeg_quality=int(stream(seed, "camera_jpeg", view).integers(JPEG_QUALITY[0], JPEG_QUALITY[1] + 1)))
    return Sensor(seed, view, exposure, levels, white_balance, **options)
