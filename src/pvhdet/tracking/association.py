"""Association of tracks to detections: the gated cost matrix of a set of Kalman filters, and
the Hungarian assignment on a cost matrix (shared by the online and offline trackers).

A detection is gated by the squared Mahalanobis distance ``d2`` under a track's predicted
measurement distribution (chi-square with 2 degrees of freedom: 9.21 keeps 99 % of true
detections, 16 keeps 99.97 %) and by a cap in metres; pairs are ranked by ground distance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from pvhdet.tracking.kalman import ConstantVelocityKalman


def filter_costs(filters: Sequence[ConstantVelocityKalman], xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(d2, nll), each T x D: every filter (predicted to the detections' time) against every
    detection position ``xy`` (D x 2 metres)."""
    d2, nll = np.zeros((len(filters), len(xy))), np.zeros((len(filters), len(xy)))
    for i, kf in enumerate(filters):
        d2[i], nll[i] = kf.surprise(xy)
    return d2, nll


def assign(cost: np.ndarray, allowed: np.ndarray) -> list[tuple[int, int]]:
    """Hungarian assignment on a T x D ``cost`` restricted to the ``allowed`` (T x D bool) pairs.

    Returns (row, col) pairs, all allowed: the assignment with the most pairs and, among those,
    the least total cost.
    """
    if cost.size == 0 or not allowed.any():
        return []
    shifted = np.where(allowed, cost - cost[allowed].min(), 0.0)  # >= 0 where allowed
    penalty = (min(cost.shape) + 1) * (shifted.max() + 1.0)  # exceeds any sum of allowed costs
    rows, cols = linear_sum_assignment(np.where(allowed, shifted, penalty))
    return [(int(r), int(c)) for r, c in zip(rows, cols) if allowed[r, c]]


def assign_beneficial(cost: np.ndarray, allowed: np.ndarray, worth: float) -> list[tuple[int, int]]:
    """The set of ``allowed`` pairs, each row and column at most once, of least total
    ``cost - worth``: a pair is taken only where it pays (``cost < worth``), and two cheap pairs
    may beat one cheaper pair that blocks them. (Rows or columns left out cost 0.)"""
    if cost.size == 0 or not allowed.any():
        return []
    gain = np.where(allowed, np.minimum(cost - worth, 0.0), 0.0)
    rows, cols = linear_sum_assignment(gain)
    return [(int(r), int(c)) for r, c in zip(rows, cols) if gain[r, c] < 0]


def associate(filters: Sequence[ConstantVelocityKalman], xy: np.ndarray, gate: float, gate_m: float) -> list[tuple[int, int]]:
    """(filter, detection) pairs of one frame: the Hungarian assignment (most pairs, then least
    summed ground distance) of the ``filters`` (predicted to the frame's time) to detection
    positions ``xy`` (D x 2 metres), a pair allowed where its squared Mahalanobis distance is
    ``<= gate`` and its ground distance ``<= gate_m`` metres.

    The Mahalanobis gate is the filter's own: tight for a track whose velocity is known (a
    detection that does not fit its motion is refused, even near), wide for a newborn one or one
    that coasted; the metre cap keeps a very uncertain track from reaching into a crowd. Ranking
    by ground distance rather than likelihood measured better on Wildtrack's perturbed
    annotations (the likelihood favours uncertain tracks' far detections)."""
    if not len(filters) or not len(xy):
        return []
    d2, _ = filter_costs(filters, xy)
    predicted = np.array([kf.mean[:2] for kf in filters])  # T x 2 metres
    dist = np.linalg.norm(predicted[:, None, :] - np.asarray(xy)[None, :, :], axis=-1)  # T x D metres
    return assign(dist, (d2 <= gate) & (dist <= gate_m))
