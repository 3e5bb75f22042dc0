"""How many seeds and test frames a MODA difference needs for a given interval: variance
components of the paired difference, and the study sizes they imply.

Model (seeds and test frames crossed: every seed's run is tested on every frame). The MODA
difference of a row minus a reference row, pooled over S seeds (paired by seed) and F test
frames, is exactly the mean of

    x[s, i] = 100 (e_ref[s, i] - e_row[s, i]) / n̄,     e = FP + FN of frame i in seed s's run,

n̄ the mean number of people per frame (MODA pooled = 100 (1 - sum e / sum n)). Consecutive
frames are not independent, so the frames enter in blocks of ``L`` consecutive frames of one
scene, taken as independent (as the block bootstrap takes them). On the block means
``x̄[s, j] = δ + a_s + b_j + c_sj`` (``a``: seed, the training variance of both rows; ``b``: block,
what a stretch of test frames does to the difference for every seed; ``c``: the rest),

    Var(Δ) = σa² / S + (σb² + σc² / S) / (F / L) = seed / S + (frame + residual / S) / F,

with ``frame = L σb²`` and ``residual = L σc²``: per-frame variances that already hold the
correlation of neighbouring frames (for independent frames, the variances of single frames).
:func:`components` estimates them from pilot runs by the two-way ANOVA method of moments on the
whole blocks (negative estimates set to 0). The half-width is ``z sqrt(Var(Δ))``, a normal
approximation; with few pilot seeds ``seed`` is itself uncertain (2 seeds give it 1 degree of
freedom), so a plan from a small pilot is a plan, not a guarantee.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from pvhdet.metrics.moda import FN, FP, N_GT
from pvhdet.metrics.statistics import BLOCK_FRAMES, by_frame, common_frames, frame_blocks

Z95 = 1.959964


@dataclass(frozen=True)
class Components:
    """Variance components of the MODA difference (MODA points²; module docstring): ``seed``, and
    the per-frame ``frame`` and ``residual`` (seed x frame) terms at the block length estimated with."""

    seed: float
    frame: float
    residual: float

    def __post_init__(self) -> None:
        if min(self.seed, self.frame, self.residual) < 0:
            raise ValueError(f"variance components must be >= 0, got {asdict(self)}")

    def variance(self, seeds: int, frames: int) -> float:
        """Var of the pooled difference over ``seeds`` seeds and ``frames`` test frames."""
        return self.seed / seeds + (self.frame + self.residual / seeds) / frames

    def half_width(self, seeds: int, frames: int, z: float = Z95) -> float:
        return z * math.sqrt(self.variance(seeds, frames))


def difference_matrix(runs: Mapping[str, np.ndarray], reference: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(S x F matrix x of the module docstring, the F frame ids): seeds paired by label when both
    sides have the same labels, else in sorted order (the same number of seeds is required)."""
    if len(runs) != len(reference):
        raise ValueError(f"the pilot needs as many seeds of each row, got {len(runs)} and {len(reference)}")
    pairs = [(s, s) for s in sorted(runs)] if set(runs) == set(reference) else list(zip(sorted(runs), sorted(reference)))
    frames = common_frames(*runs.values(), *reference.values())
    a = by_frame([runs[s] for s, _ in pairs], frames)  # S x F x 7
    b = by_frame([reference[r] for _, r in pairs], frames)
    n_mean = a[..., N_GT].mean()
    errors = lambda rows: rows[..., FP] + rows[..., FN]
    return 100.0 * (errors(b) - errors(a)) / n_mean, frames


def components(runs: Mapping[str, np.ndarray], reference: Mapping[str, np.ndarray], block_frames: int = BLOCK_FRAMES) -> Components:
    """The variance components of ``runs`` minus ``reference`` (per-frame rows by seed label, the
    same test frames) over blocks of ``block_frames`` frames (module docstring; a scene's last,
    shorter block is left out). ValueError for fewer than 2 seeds or 2 whole blocks."""
    x, frames = difference_matrix(runs, reference)
    blocks = frame_blocks(frames, block_frames)
    whole = [j for j in range(int(blocks.max()) + 1) if np.sum(blocks == j) == block_frames]
    S, J = x.shape[0], len(whole)
    if S < 2 or J < 2:
        raise ValueError(f"the pilot needs at least 2 seeds of each row and 2 whole blocks of {block_frames} frames, got {S} seeds, {J} blocks")
    x = np.stack([x[:, blocks == j].mean(axis=1) for j in whole], axis=1)  # S x J block means
    seed_means, block_means, grand = x.mean(axis=1), x.mean(axis=0), x.mean()
    ms_seed = J * np.sum((seed_means - grand) ** 2) / (S - 1)
    ms_block = S * np.sum((block_means - grand) ** 2) / (J - 1)
    ms_residual = np.sum((x - seed_means[:, None] - block_means[None, :] + grand) ** 2) / ((S - 1) * (J - 1))
    return Components(
        seed=float(max(0.0, (ms_seed - ms_residual) / J)),
        frame=float(block_frames * max(0.0, (ms_block - ms_residual) / S)),
        residual=float(block_frames * ms_residual),
    )


def frames_needed(c: Components, seeds: int, half_width: float, z: float = Z95) -> int | None:
    """The fewest test frames for which ``seeds`` seeds give at most ``half_width``; None where the
    seed term alone exceeds it (more frames cannot help: more seeds are needed)."""
    budget = (half_width / z) ** 2 - c.seed / seeds
    if budget <= 0:
        return None
    return max(1, math.ceil((c.frame + c.residual / seeds) / budget))


def plan(c: Components, half_width: float = 0.5, seeds: range = range(2, 21), z: float = Z95) -> list[dict]:
    """For each seed count: the test frames needed for ``half_width`` (None: not reachable) and
    the half-width with unlimited frames (the seed term's floor)."""
    return [{"seeds": s, "frames": frames_needed(c, s, half_width, z), "floor": z * math.sqrt(c.seed / s)} for s in seeds]
