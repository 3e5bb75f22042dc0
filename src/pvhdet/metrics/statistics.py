"""Statistics over runs: mean and spread over seeds, and bootstrap intervals of paired differences.

A test writes its per-frame rows (``per_frame.csv``: frame, TP, FP, FN, N_gt, MODP sum, N_pred),
so the difference of a score between two configurations (each trained with several seeds, all
tested on the same frames) can be resampled exactly: a draw weights each seed's run and each test
frame by how often the draw picked it, sums the weighted rows of each configuration
(:func:`pooled`), scores both sums (:func:`~pvhdet.metrics.moda.scores_of_sums`: MODA, MODP,
precision and recall are ratios of sums) and takes the difference; the 2.5 and 97.5 percentiles
of ``resamples`` draws are the 95 % interval. Two intervals:

- :func:`paired_difference`, **frame-only**: the frames are drawn one by one with replacement
  (the same draw for both configurations and every seed: paired by frame), the seeds are kept.
  It describes these trained models on test frames like these: training variance is left out.
- :func:`hierarchical_difference`, **seeds and frames**: each draw also draws the seeds with
  replacement (by seed label for both configurations together when they have the same seeds, as
  a sweep's rows do; else each configuration's own), and draws the test frames in blocks of
  ``block_frames`` consecutive frames of one test scene (:func:`frame_blocks`; a block never
  spans two scenes, i.e. two dataset folders, whose frame ids :mod:`pvhdet.data.folders` numbers
  apart: held-out test scenes are folders), since consecutive frames of a clip show the same people and are not
  independent. Seeds and frames are crossed, not nested (every seed is tested on the same
  frames), so one frame draw serves all drawn seeds: a frame where one configuration is better
  counts for every seed, as it does in the estimate. Setting ``block_frames`` to a scene's
  length resamples whole test scenes.

Scores that are not sums over frames (tracking's MOTA and IDF1 count identities over whole
sequences) cannot be resampled by frame: :func:`seed_difference` compares them by seed, a paired
t interval over the seeds both configurations have.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence

import numpy as np
import scipy.stats

from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.metrics.moda import FRAME, scores_of_sums

BLOCK_FRAMES = 10  # default block of the hierarchical bootstrap: 5 s at the MultiviewX rate of 2 frames/s


PER_FRAME_HEADER = "frame,tp,fp,fn,n_gt,modp_sum,n_pred"  # the columns of per_frame.csv (MODA.frame_rows)


def write_per_frame(path, rows: np.ndarray) -> None:
    """F x 7 rows of :meth:`~pvhdet.metrics.moda.MODA.frame_rows` as a ``per_frame.csv``."""
    np.savetxt(path, rows, fmt=["%d", "%d", "%d", "%d", "%d", "%.6f", "%d"], delimiter=",", header=PER_FRAME_HEADER, comments="")


def read_per_frame(path) -> np.ndarray:
    """A ``per_frame.csv`` as F x 7 float64 rows."""
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (0 for a single value)."""
    values = list(values)
    return statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def seed_difference(treatment: Mapping[str, float], control: Mapping[str, float], level: float = 0.95) -> dict | None:
    """``treatment - control`` of one score per seed (keyed by seed label), paired by seed: the mean
    difference over the seeds both have, with its Student t interval (``level``, n - 1 degrees of
    freedom); None with fewer than 2 such seeds."""
    seeds = sorted(set(treatment) & set(control))
    if len(seeds) < 2:
        return None
    d = np.array([treatment[k] - control[k] for k in seeds], dtype=np.float64)
    half = scipy.stats.t.ppf(0.5 + level / 2, len(d) - 1) * d.std(ddof=1) / np.sqrt(len(d))
    return {"difference": float(d.mean()), "ci_low": float(d.mean() - half), "ci_high": float(d.mean() + half), "seeds": len(d)}


def common_frames(*runs: np.ndarray) -> np.ndarray:
    """The sorted frame ids of per-frame rows ``runs``."""
    return np.unique(np.concatenate([r[:, FRAME] for r in runs]))


def by_frame(runs: Sequence[np.ndarray], frames: np.ndarray) -> np.ndarray:
    """seeds x F x 7: each run's rows in the order of ``frames`` (every run has every frame)."""
    out = []
    for rows in runs:
        order = {int(f): i for i, f in enumerate(rows[:, FRAME])}
        missing = [int(f) for f in frames if int(f) not in order]
        if missing:
            raise ValueError(f"a run lacks frames {missing[:5]}: runs must be tested on the same frames")
        out.append(rows[[order[int(f)] for f in frames]])
    return np.stack(out)


def scene_of(frames) -> np.ndarray:
    """The test scene (dataset folder) of each frame id."""
    return np.asarray(frames, dtype=np.int64) // FOLDER_STRIDE


def frame_blocks(frames: np.ndarray, block_frames: int) -> np.ndarray:
    """The block number of each of the sorted frame ids ``frames``: runs of ``block_frames``
    consecutive test frames of one test scene (one dataset folder: ``frame // FOLDER_STRIDE``), the
    last block of a scene shorter when its frames do not divide evenly."""
    if int(block_frames) != block_frames or block_frames < 1:
        raise ValueError(f"block_frames must be a positive integer, got {block_frames!r}")
    _, first, counts = np.unique(scene_of(frames), return_index=True, return_counts=True)  # sorted ids: scenes are contiguous
    position = np.arange(len(frames)) - np.repeat(first, counts)  # of each frame within its scene
    return np.cumsum(position % block_frames == 0) - 1


def pooled(rows: np.ndarray, seed_weights: np.ndarray, frame_weights: np.ndarray) -> np.ndarray:
    """R x 7: the rows (seeds x F x 7) summed with each draw's weights (R x seeds, R x F)."""
    return np.einsum("rs,rf,sfk->rk", seed_weights, frame_weights, rows, optimize=True)


def _counts(drawn: np.ndarray, n: int) -> np.ndarray:
    """R x n float counts of each of ``n`` items in each row of the R x m draws ``drawn``."""
    R = len(drawn)
    return np.bincount((np.arange(R)[:, None] * n + drawn).ravel(), minlength=R * n).reshape(R, n).astype(np.float64)


def _frame_weights(rng: np.random.Generator, blocks: np.ndarray, resamples: int) -> np.ndarray:
    """R x F: how often each frame is in each draw of as many blocks as there are, with replacement."""
    n = int(blocks.max()) + 1
    return _counts(rng.integers(0, n, size=(resamples, n)), n)[:, blocks]


def _seed_weights(rng: np.random.Generator, seeds: int, resamples: int) -> np.ndarray:
    """R x seeds: how often each seed is in each draw of ``seeds`` seeds with replacement."""
    return _counts(rng.integers(0, seeds, size=(resamples, seeds)), seeds)


def _interval(a: np.ndarray, b: np.ndarray, weights_a, weights_b, frame_weights, metric: str) -> tuple[float, float, float]:
    """The point difference (every seed and frame once) and the 95 % percentile interval of the draws."""
    ones_a, ones_b, ones_f = np.ones((1, len(a))), np.ones((1, len(b))), np.ones((1, a.shape[1]))
    point = scores_of_sums(pooled(a, ones_a, ones_f))[metric][0] - scores_of_sums(pooled(b, ones_b, ones_f))[metric][0]
    diffs = scores_of_sums(pooled(a, weights_a, frame_weights))[metric] - scores_of_sums(pooled(b, weights_b, frame_weights))[metric]
    low, high = np.percentile(diffs, [2.5, 97.5])
    return float(point), float(low), float(high)


def paired_difference(
    runs: Sequence[np.ndarray], reference: Sequence[np.ndarray], metric: str = "moda", resamples: int = 2000, seed: int = 0
) -> dict[str, float]:
    """``metric`` of ``runs`` minus that of ``reference`` (per-frame rows of each seed's run),
    the counts pooled over seeds, with the frame-only 95 % interval (module docstring)."""
    frames = common_frames(*runs, *reference)
    a, b = by_frame(runs, frames), by_frame(reference, frames)  # seeds x F x 7
    rng = np.random.default_rng(seed)
    frame_weights = _counts(rng.integers(0, len(frames), size=(resamples, len(frames))), len(frames))
    point, low, high = _interval(a, b, np.ones((resamples, len(a))), np.ones((resamples, len(b))), frame_weights, metric)
    return {"difference": point, "ci_low": low, "ci_high": high, "frames": len(frames), "resamples": resamples}


def hierarchical_difference(
    runs: Mapping[str, np.ndarray],
    reference: Mapping[str, np.ndarray],
    metric: str = "moda",
    resamples: int = 2000,
    block_frames: int = BLOCK_FRAMES,
    seed: int = 0,
) -> dict[str, float] | None:
    """``metric`` of ``runs`` minus that of ``reference`` (per-frame rows by seed label), the
    counts pooled over seeds, with the 95 % interval over seeds and blocks of test frames (module
    docstring). None when either side has fewer than 2 seeds (no seed variance to resample)."""
    if len(runs) < 2 or len(reference) < 2:
        return None
    paired = set(runs) == set(reference)
    labels_a = sorted(runs)
    labels_b = labels_a if paired else sorted(reference)
    frames = common_frames(*runs.values(), *reference.values())
    a = by_frame([runs[s] for s in labels_a], frames)
    b = by_frame([reference[s] for s in labels_b], frames)
    blocks = frame_blocks(frames, block_frames)
    rng = np.random.default_rng(seed)
    weights_a = _seed_weights(rng, len(a), resamples)
    weights_b = weights_a if paired else _seed_weights(rng, len(b), resamples)
    point, low, high = _interval(a, b, weights_a, weights_b, _frame_weights(rng, blocks, resamples), metric)
    return {
        "difference": point, "ci_low": low, "ci_high": high, "frames": len(frames), "resamples": resamples,
        "seeds": [len(a), len(b)], "seeds_paired": paired, "block_frames": int(block_frames), "blocks": int(blocks.max()) + 1,
        "scenes": len(np.unique(scene_of(frames))),
    }  # fmt: skip
