"""Procedural textures of the static world: paving, far ground and building facades (RGB uint8).

Every texture is a pure function of its size, resolution and the generator it draws from.
"""

from __future__ import annotations

import math

import cv2
import numpy as np


def _noise(rng: np.random.Generator, shape: tuple[int, int], scale: float) -> np.ndarray:
    """Smooth float32 noise (std below 1) with features of about ``scale`` texels."""
    scale = max(float(scale), 1.0)
    sh, sw = int(math.ceil(shape[0] / scale)) + 2, int(math.ceil(shape[1] / scale)) + 2
    small = rng.normal(size=(sh, sw)).astype(np.float32)
    big = cv2.resize(small, (int(round(sw * scale)), int(round(sh * scale))), interpolation=cv2.INTER_CUBIC)
    return big[: shape[0], : shape[1]]


def paving_texture(width_m: float, height_m: float, texel: float, rng: np.random.Generator) -> np.ndarray:
    """RGB uint8 texture of pavers (running-bond bricks or square slabs) with grout, per-stone
    colour variation and smooth stains, ``texel`` metres per texel (no per-texel grain: it would
    make the PNGs much larger)."""
    h, w = int(round(height_m / texel)), int(round(width_m / texel))
    style = rng.integers(3)
    pw, ph = [(0.4, 0.2), (0.5, 0.5), (0.3, 0.3)][style]
    base = np.array([[0.55, 0.53, 0.50], [0.62, 0.55, 0.46], [0.55, 0.36, 0.30]])[rng.integers(3)] * rng.uniform(0.85, 1.1)
    y = (np.arange(h, dtype=np.float32) + 0.5) * texel
    x = (np.arange(w, dtype=np.float32) + 0.5) * texel
    row = np.floor(y / ph).astype(np.int64)
    shift = np.where(row % 2 == 1, pw / 2 if style == 0 else 0.0, 0.0).astype(np.float32)
    xs = x[None, :] + shift[:, None]
    col = np.floor(xs / pw).astype(np.int64)
    fx = xs / pw - col
    fy = (y / ph - row)[:, None]
    grout = np.minimum(np.minimum(fx, 1 - fx) * pw, np.minimum(fy, 1 - fy) * ph) < 0.008 + 0.5 * texel
    stone = rng.normal(0, 0.06, (int(row.max()) + 2, int(col.max()) + 2)).astype(np.float32)
    shade = 1.0 + stone[row[:, None], col] + 0.08 * _noise(rng, (h, w), 2.0 / texel) + 0.03 * _noise(rng, (h, w), 0.15 / texel)
    shade = np.where(grout, 0.6, shade)
    tex = np.clip(shade[..., None] * base[None, None].astype(np.float32), 0, 1)
    return (tex * 255).astype(np.uint8)


def asphalt_texture(size: int, texel: float, rng: np.random.Generator) -> np.ndarray:
    """A coarse far-ground texture (asphalt and grass patches), ``size`` x ``size`` texels."""
    n = _noise(rng, (size, size), 40.0 / texel)
    grass = (n > 0.3)[..., None]
    grey = np.array([0.38, 0.38, 0.37]) * (1 + 0.06 * _noise(rng, (size, size), 2.0 / texel))[..., None]
    green = np.array([0.25, 0.36, 0.17]) * (1 + 0.1 * _noise(rng, (size, size), 1.0 / texel))[..., None]
    return (np.clip(np.where(grass, green, grey), 0, 1) * 255).astype(np.uint8)


def facade_texture(width_m: float, height_m: float, rng: np.random.Generator, texel: float = 0.1) -> np.ndarray:
    """A building facade: wall colour with noise and a grid of windows, row 0 at the top."""
    h, w = max(2, int(height_m / texel)), max(2, int(width_m / texel))
    wall = np.array([[0.75, 0.72, 0.66], [0.6, 0.58, 0.55], [0.7, 0.55, 0.45], [0.82, 0.8, 0.76], [0.5, 0.45, 0.4]])[rng.integers(5)]
    tex = np.ones((h, w, 3), np.float32) * wall * (1 + 0.04 * _noise(rng, (h, w), 8.0))[..., None]
    floor_h, win_w, pitch = rng.uniform(3.0, 3.6), rng.uniform(1.0, 1.8), rng.uniform(2.5, 4.0)
    glass = np.array([0.25, 0.3, 0.38])
    y = (np.arange(h) + 0.5) * texel
    x = (np.arange(w) + 0.5) * texel
    in_row = ((height_m - y) % floor_h > 0.9) & ((height_m - y) % floor_h < 2.4) & (y < height_m - 0.6)
    in_col = ((x - 0.5 * pitch) % pitch) < win_w
    win = in_row[:, None] & in_col[None, :]
    tint = 1 + 0.15 * rng.normal(size=(int(height_m / floor_h) + 2, int(width_m / pitch) + 2))
    t = tint[((height_m - y) // floor_h).astype(int)[:, None], (x // pitch).astype(int)[None, :]]
    tex = np.where(win[..., None], glass * t[..., None], tex)
    return (np.clip(tex, 0, 1) * 255).astype(np.uint8)
