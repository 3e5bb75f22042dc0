"""Statistics over runs: mean and spread over seeds, and paired bootstrap intervals of differences.

A test writes its per-frame rows (``per_frame.csv``: frame, TP, FP, FN, N_gt, MODP sum, N_pred),
so a difference between two configurations can be resampled exactly: draw the test frames with
replacement (the same draw for both configurations and every seed: paired by frame), pool the
counts over the seeds, score both (:func:`~pvhdet.metrics.moda.scores_of_rows`) and take the
difference; the 2.5 and 97.5 percentiles of ``resamples`` draws are the 95 % interval.
"""

from __future__ import annotations

import statistics
from collections.abc import Sequence

import numpy as np

from pvhdet.metrics.moda import FRAME, scores_of_rows


def read_per_frame(path) -> np.ndarray:
    """A ``per_frame.csv`` as F x 7 float64 rows."""
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (0 for a single value)."""
    values = list(values)
    return statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else 0.0


def _by_frame(runs: Sequence[np.ndarray], frames: np.ndarray) -> np.ndarray:
    """seeds x F x 7: each run's rows in the order of ``frames`` (every run has every frame)."""
    out = []
    for rows in runs:
        order = {int(f): i for i, f in enumerate(rows[:, FRAME])}
        missing = [int(f) for f in frames if int(f) not in order]
        if missing:
            raise ValueError(f"a run lacks frames {missing[:5]}: runs must be tested on the same frames")
        out.append(rows[[order[int(f)] for f in frames]])
    return np.stack(out)


def paired_difference(
    runs: Sequence[np.ndarray], reference: Sequence[np.ndarray], metric: str = "moda", resamples: int = 2000, seed: int = 0
) -> dict[str, float]:
    """``metric`` of ``runs`` minus that of ``reference`` (per-frame rows of each seed's run),
    the counts pooled over seeds, with a paired bootstrap 95 % interval over test frames."""
    frames = np.unique(np.concatenate([r[:, FRAME] for r in (*runs, *reference)]))
    a, b = _by_frame(runs, frames), _by_frame(reference, frames)  # seeds x F x 7
    score = lambda rows: scores_of_rows(rows.reshape(-1, rows.shape[-1]))[0][metric]
    point = score(a) - score(b)
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, len(frames), size=(resamples, len(frames)))
    diffs = np.array([score(a[:, d]) - score(b[:, d]) for d in draws])
    low, high = np.percentile(diffs, [2.5, 97.5])
    return {"difference": point, "ci_low": float(low), "ci_high": float(high), "frames": len(frames), "resamples": resamples}
