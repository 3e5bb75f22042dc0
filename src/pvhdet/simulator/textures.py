"""Procedural textures of the static world: paving, far ground and building facades (RGB uint8).

Every texture is a pure function of its size, resolution and the generator it draws from. The
``random_*`` textures are the wider families domain randomization (``scene_textures``) draws
from: cobbles, slabs, bricks, concrete and asphalt grounds; plaster, brick and panel facades
with varied windows, shop fronts and cornices.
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
    style = rng.integers(3)
    size = [(0.4, 0.2), (0.5, 0.5), (0.3, 0.3)][style]
    base = np.array([[0.55, 0.53, 0.50], [0.62, 0.55, 0.46], [0.55, 0.36, 0.30]])[rng.integers(3)] * rng.uniform(0.85, 1.1)
    return _pavers(width_m, height_m, texel, size, 0.5 if style == 0 else 0.0, base, rng)


def _pavers(
    width_m: float,
    height_m: float,
    texel: float,
    size: tuple[float, float],
    bond: float,
    base: np.ndarray,
    rng: np.random.Generator,
    grout_width: float = 0.008,
    grout_shade: float = 0.6,
    stone_sigma: float = 0.06,
    corner: float = 0.0,
    dome: float = 0.0,
) -> np.ndarray:
    """Pavers ``size`` = (width, height) metres in rows, every other row shifted by ``bond`` of
    a width, ``grout_width`` metres of grout at ``grout_shade``, per-stone shade deviation
    ``stone_sigma``, stone corners rounded by ``corner`` metres and stones darkening by up to
    ``dome`` towards their edges (cobbles), in colour ``base`` (RGB)."""
    h, w = int(round(height_m / texel)), int(round(width_m / texel))
    pw, ph = size
    y = (np.arange(h, dtype=np.float32) + 0.5) * texel
    x = (np.arange(w, dtype=np.float32) + 0.5) * texel
    row = np.floor(y / ph).astype(np.int64)
    shift = np.where(row % 2 == 1, pw * bond, 0.0).astype(np.float32)
    xs = x[None, :] + shift[:, None]
    col = np.floor(xs / pw).astype(np.int64)
    fx = xs / pw - col
    fy = (y / ph - row)[:, None]
    edge_x, edge_y = np.minimum(fx, 1 - fx) * pw, np.minimum(fy, 1 - fy) * ph  # distances to the stone's sides
    edge = np.minimum(edge_x, edge_y)
    if corner > 0:
        near = (edge_x < corner) & (edge_y < corner)
        edge = np.where(near, corner - np.hypot(corner - edge_x, corner - edge_y), edge)
    grout = edge < grout_width + 0.5 * texel
    stone = rng.normal(0, stone_sigma, (int(row.max()) + 2, int(col.max()) + 2)).astype(np.float32)
    shade = 1.0 + stone[row[:, None], col] + 0.08 * _noise(rng, (h, w), 2.0 / texel) + 0.03 * _noise(rng, (h, w), 0.15 / texel)
    if dome > 0:
        shade = shade - dome * (1 - np.clip(edge / (0.3 * min(pw, ph)), 0, 1))
    shade = np.where(grout, grout_shade, shade)
    tex = np.clip(shade[..., None] * base[None, None].astype(np.float32), 0, 1)
    return (tex * 255).astype(np.uint8)


WARM_SHARE = 0.75  # of the ground and wall colours have warm hues (reds, browns, beiges, sands)


def _muted_colour(rng: np.random.Generator, saturation: tuple[float, float], value: tuple[float, float], warm: float = 0.0) -> np.ndarray:
    """An RGB colour with saturation and value drawn from the given ranges, of a warm hue
    (red .. yellow) with probability ``warm``, else of any hue."""
    hue = rng.uniform(0, 30) if rng.random() < warm else rng.uniform(0, 180)  # OpenCV hues: 0..180
    hsv = np.uint8([[[hue, rng.uniform(*saturation) * 255, rng.uniform(*value) * 255]]])
    return cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB)[0, 0].astype(np.float64) / 255.0


GROUND_STYLES = ("cobbles", "slabs", "bricks", "concrete", "asphalt")


def random_ground_texture(width_m: float, height_m: float, texel: float, rng: np.random.Generator) -> np.ndarray:
    """scene_textures: a paved ground of one of ``GROUND_STYLES`` at a random size and colour."""
    style = GROUND_STYLES[rng.integers(len(GROUND_STYLES))]
    base = _muted_colour(rng, (0.0, 0.3), (0.35, 0.75), WARM_SHARE)
    if style == "asphalt":
        h, w = int(round(height_m / texel)), int(round(width_m / texel))
        shade = 1.0 + 0.1 * _noise(rng, (h, w), 3.0 / texel) + 0.04 * _noise(rng, (h, w), 0.3 / texel)
        return (np.clip(shade[..., None] * (base * 0.7)[None, None].astype(np.float32), 0, 1) * 255).astype(np.uint8)
    if style == "cobbles":
        a = rng.uniform(0.12, 0.26)
        size, bond, extra = (
            (a * rng.uniform(0.9, 1.3), a),
            rng.uniform(0.3, 0.7),
            dict(corner=0.35 * a, dome=rng.uniform(0.1, 0.3), grout_width=0.015),
        )
    elif style == "slabs":
        a = rng.uniform(0.3, 0.8)
        size, bond, extra = (a, a * rng.choice([1.0, 0.5])), rng.choice([0.0, 0.5]), {}
    elif style == "bricks":
        a = rng.uniform(0.16, 0.3)
        size, bond, extra = (a, a / 2), 0.5, {}
    else:  # concrete
        a = rng.uniform(1.0, 2.5)
        size, bond, extra = (a, a), 0.0, dict(grout_width=0.004, stone_sigma=0.03)
    extra.setdefault("stone_sigma", rng.uniform(0.03, 0.12))
    return _pavers(width_m, height_m, texel, size, bond, base, rng, grout_shade=rng.uniform(0.35, 0.85), **extra)


def random_far_texture(size: int, texel: float, rng: np.random.Generator) -> np.ndarray:
    """scene_textures: far ground of asphalt and grass patches of random colours and shares."""
    n = _noise(rng, (size, size), rng.uniform(15.0, 60.0) / texel)
    grass = (n > rng.uniform(-0.3, 0.6))[..., None]
    grey = _muted_colour(rng, (0.0, 0.15), (0.25, 0.55)) * (1 + 0.06 * _noise(rng, (size, size), 2.0 / texel))[..., None]
    green = _muted_colour(rng, (0.3, 0.7), (0.25, 0.5)) * (1 + 0.1 * _noise(rng, (size, size), 1.0 / texel))[..., None]
    green[..., 0] = np.minimum(green[..., 0], green[..., 1])  # grass hues: green to olive
    return (np.clip(np.where(grass, green, grey), 0, 1) * 255).astype(np.uint8)


def asphalt_texture(size: int, texel: float, rng: np.random.Generator) -> np.ndarray:
    """A coarse far-ground texture (asphalt and grass patches), ``size`` x ``size`` texels."""
    n = _noise(rng, (size, size), 40.0 / texel)
    grass = (n > 0.3)[..., None]
    grey = np.array([0.38, 0.38, 0.37]) * (1 + 0.06 * _noise(rng, (size, size), 2.0 / texel))[..., None]
    green = np.array([0.25, 0.36, 0.17]) * (1 + 0.1 * _noise(rng, (size, size), 1.0 / texel))[..., None]
    return (np.clip(np.where(grass, green, grey), 0, 1) * 255).astype(np.uint8)


FACADE_TEXEL = 0.08  # metres per texel of the random facades


def random_facade_texture(width_m: float, height_m: float, rng: np.random.Generator, texel: float = FACADE_TEXEL) -> np.ndarray:
    """scene_textures: a facade of plaster, brick or panels in any muted colour, with a grid of
    framed windows (or none), an optional shop front and cornices, row 0 at the top."""
    h, w = max(2, int(height_m / texel)), max(2, int(width_m / texel))
    wall = _muted_colour(rng, (0.0, 0.35), (0.35, 0.92), WARM_SHARE)
    material = rng.integers(3)
    if material == 0:  # plaster
        tex = (
            np.ones((h, w, 3), np.float32) * wall * (1 + 0.05 * _noise(rng, (h, w), 1.0 / texel) + 0.03 * _noise(rng, (h, w), 0.2 / texel))[..., None]
        )
    else:  # bricks or panels: pavers standing up
        size = (0.24, 0.075) if material == 1 else (rng.uniform(1.0, 2.0), rng.uniform(0.8, 1.6))
        tex = (
            _pavers(w * texel, h * texel, texel, size, 0.5 if material == 1 else 0.0, wall, rng, 0.006, rng.uniform(0.6, 1.15), 0.05).astype(
                np.float32
            )
            / 255
        )
    y = (np.arange(h) + 0.5) * texel  # from the top
    x = (np.arange(w) + 0.5) * texel
    floor_h = rng.uniform(2.8, 4.0)
    level = (height_m - y) / floor_h  # floors from the ground
    in_floor = (height_m - y) % floor_h
    if rng.random() < 0.4:  # cornices between floors
        band = (in_floor < rng.uniform(0.15, 0.35))[:, None] & (height_m - y > 1.0)[:, None]
        tex = np.where(band[..., None], tex * rng.uniform(0.6, 1.3), tex)
    if rng.random() < 0.9:
        win_w, win_h = rng.uniform(0.8, 2.2), rng.uniform(1.0, 2.2)
        pitch = win_w + rng.uniform(0.5, 2.5)
        sill = rng.uniform(0.6, max(0.7, floor_h - win_h - 0.2))
        glass = _muted_colour(rng, (0.0, 0.4), (0.1, 0.75))
        frame = rng.choice([0.95, 0.15, 1.0]) * (wall if rng.random() < 0.3 else np.ones(3))
        edge = 0.1
        in_row = (in_floor > sill) & (in_floor < sill + win_h) & (y < height_m - 0.6) & (level >= 1)
        u = (x - 0.5 * pitch) % pitch
        in_col = u < win_w
        frame_row = (in_floor > sill - edge) & (in_floor < sill + win_h + edge) & (y < height_m - 0.6) & (level >= 1)
        frame_col = (u > pitch - edge) | (u < win_w + edge)
        tint = 1 + 0.15 * rng.normal(size=(int(height_m / floor_h) + 2, int(width_m / pitch) + 2))
        t = tint[level.astype(int)[:, None], (x // pitch).astype(int)[None, :]]
        tex = np.where((frame_row[:, None] & frame_col[None, :])[..., None], frame, tex)
        tex = np.where((in_row[:, None] & in_col[None, :])[..., None], glass * t[..., None], tex)
    if rng.random() < 0.5:  # a shop front on the ground floor
        shop = ((level < 1) & (height_m - y > 0.4) & (height_m - y < floor_h - 0.5))[:, None] & ((x % rng.uniform(3.0, 6.0)) > 0.4)[None, :]
        tex = np.where(shop[..., None], _muted_colour(rng, (0.0, 0.3), (0.1, 0.5)), tex)
    return (np.clip(tex, 0, 1) * 255).astype(np.uint8)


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
