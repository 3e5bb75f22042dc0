"""Clothing patterns (domain randomization ``people_patterns``): stripes, pinstripes, checks, dots, colour blocks, denim.

A pattern mixes a garment's colour with a second colour by a pattern value ``p`` in [0, 1] of
texture coordinates anchored at the person's projected neck and scaled by the pattern's size
in metres at the person's depth, so it moves and shrinks with the person. It is drawn over the
already shaded body pixels (the second colour gets each pixel's shading), inside the part's
label pixels only: silhouettes do not change. Periodic patterns fade to their mean colour
where their period shrinks below ``FADE_PIXELS`` (no aliasing on distant people).
"""

from __future__ import annotations

import numpy as np

PATTERNS = ("plain", "stripes", "pinstripes", "checks", "dots", "block", "denim")
PLAIN = 0
PERIODIC = np.array([False, True, True, True, True, False, False])  # fade with the period
MEAN = np.array([0.0, 0.5, 0.15, 0.5, 0.2, 0.0, 0.0])  # the mean p a faded pattern keeps
FADE_PIXELS = (1.5, 3.0)  # period (pixels) below which a periodic pattern is flat, and above which it is full

# The chance of each pattern (PATTERNS order) per clothing slot, and its size range (metres):
# a period, or for a block the depth of the upper colour below the neck.
SLOT_PATTERNS = {
    "shirt": (0.38, 0.18, 0.07, 0.15, 0.07, 0.15, 0.0),
    "shirt2": (0.5, 0.15, 0.05, 0.15, 0.05, 0.1, 0.0),
    "trousers": (0.45, 0.0, 0.05, 0.05, 0.0, 0.0, 0.45),
    "hat": (0.8, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0),
    "bag": (0.7, 0.1, 0.0, 0.2, 0.0, 0.0, 0.0),
}
SCALE = {
    "stripes": (0.04, 0.14),
    "pinstripes": (0.02, 0.05),
    "checks": (0.05, 0.16),
    "dots": (0.03, 0.08),
    "block": (0.12, 0.35),
    "denim": (1.0, 1.0),
}


def sample_pattern(rng: np.random.Generator, slot: str, colour: np.ndarray) -> tuple[int, np.ndarray, float]:
    """A pattern of clothing ``slot`` (plain for skin, hair and shoes) over ``colour`` (RGB): its
    index, second colour (a contrast, a darker or lighter shade, or any colour) and size."""
    chances = SLOT_PATTERNS.get(slot)
    if chances is None:
        return PLAIN, np.zeros(3), 1.0
    kind = int(rng.choice(len(PATTERNS), p=np.asarray(chances) / sum(chances)))
    if kind == PLAIN:
        return PLAIN, np.zeros(3), 1.0
    name = PATTERNS[kind]
    u = rng.random()
    if name == "denim":
        second = np.clip(colour * rng.uniform(1.3, 1.8) + 0.05, 0, 1)  # faded threads
    elif u < 0.35:
        second = np.clip(1.0 - colour + rng.normal(0, 0.08, 3), 0, 1)
    elif u < 0.7:
        second = np.clip(colour * rng.choice([rng.uniform(0.3, 0.6), rng.uniform(1.5, 2.5)]) + rng.normal(0, 0.03, 3), 0, 1)
    else:
        second = rng.uniform(0.05, 0.95, 3)
    return kind, second, float(rng.uniform(*SCALE[name]))


def _band(t: np.ndarray, duty: float, period_px: np.ndarray) -> np.ndarray:
    """Anti-aliased bands: 1 on the first ``duty`` of every unit of ``t`` (centred on integers)."""
    tri = np.abs(t - np.round(t))  # 0 at band centres .. 0.5 between
    return np.clip(0.5 + (duty / 2 - tri) * period_px, 0.0, 1.0)


def _hash01(*ints: np.ndarray) -> np.ndarray:
    """A deterministic hash of integer coordinates to [0, 1)."""
    h = np.uint32(2166136261)
    for a in ints:
        h = (h ^ a.astype(np.int64).astype(np.uint32)) * np.uint32(16777619)
    h ^= h >> np.uint32(15)
    return (h & np.uint32(0xFFFF)).astype(np.float32) / 65536.0


def pattern_value(kind: np.ndarray, u: np.ndarray, v: np.ndarray, period_px: np.ndarray, du: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """p in [0, 1] of patterns ``kind`` (M) at texture coordinates ``u, v`` (M, in periods; ``v``
    down) with ``period_px`` pixels per period; ``du, dv`` are the integer pixel offsets from the anchor."""
    p = np.zeros(len(kind), np.float32)
    for k, name in enumerate(PATTERNS):
        sel = kind == k
        if k == PLAIN or not sel.any():
            continue
        a, b, s = u[sel], v[sel], period_px[sel]
        if name == "stripes":
            p[sel] = _band(b, 0.5, s)
        elif name == "pinstripes":
            p[sel] = _band(a, 0.15, s)
        elif name == "checks":
            p[sel] = 0.5 * (_band(a, 0.5, s) + _band(b, 0.5, s))
        elif name == "dots":
            row = np.floor(b)
            r = np.hypot(a + 0.5 * row - np.round(a + 0.5 * row), b - row - 0.5)
            p[sel] = np.clip(0.5 + (0.25 - r) * s, 0.0, 1.0)
        elif name == "block":
            p[sel] = np.clip(0.5 + (b - 1.0) * s, 0.0, 1.0)  # the second colour below ``scale`` metres under the neck
        else:  # denim: fine vertical threads and grain
            p[sel] = 0.45 * _hash01(du[sel]) + 0.35 * _hash01(du[sel], dv[sel])
    lo, hi = FADE_PIXELS
    fade = np.where(PERIODIC[kind], np.clip((period_px - lo) / (hi - lo), 0.0, 1.0), 1.0).astype(np.float32)
    return MEAN[kind].astype(np.float32) + fade * (p - MEAN[kind].astype(np.float32))


def paint_patterns(
    canvas: np.ndarray,
    labels: np.ndarray,
    kind: np.ndarray,
    albedo: np.ndarray,
    second: np.ndarray,
    period_px: np.ndarray,
    anchor: np.ndarray,
) -> None:
    """Draw the patterns of the labelled pixels of ``canvas`` (H x W x 3 uint8 BGR, in place).

    ``labels`` (H x W int) index the per-label arrays: ``kind`` (L, 0 for none and for label 0),
    ``albedo`` and ``second`` (L x 3 BGR, 0..255: the part's unshaded colour and the pattern's
    second colour), ``period_px`` (L, pixels per pattern unit) and ``anchor`` (L x 2 pixels).
    """
    ys, xs = np.nonzero(kind[labels] != PLAIN)
    if len(ys) == 0:
        return
    lab = labels[ys, xs]
    k, s = kind[lab], period_px[lab]
    dx, dy = xs - anchor[lab, 0], ys - anchor[lab, 1]
    p = pattern_value(k, dx / s, dy / s, s, np.floor(dx), np.floor(dy))[:, None]
    pixel = canvas[ys, xs].astype(np.float32)
    weights = np.array([0.114, 0.587, 0.299], np.float32)  # BGR luma
    shade = (pixel @ weights) / np.maximum(albedo[lab].astype(np.float32) @ weights, 8.0)
    target = second[lab].astype(np.float32) * np.minimum(shade, 2.0)[:, None]
    canvas[ys, xs] = np.clip(pixel + p * (target - pixel) + 0.5, 0, 255).astype(np.uint8)
