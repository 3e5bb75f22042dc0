"""MODA / MODP / precision / recall of ground-plane detections (CLEAR MOD), as a torchmetrics Metric.

Per frame, predictions are matched one-to-one to ground truth by the Hungarian algorithm on the
Euclidean ground distance; pairs farther than the threshold cannot match. Over all frames:
``MODA = 1 - (FP + FN) / N_gt``, ``MODP = sum(1 - d / threshold) / TP`` over the matches,
``precision = TP / (TP + FP)``, ``recall = TP / N_gt``, all reported in percent.

Reference tools: the Python evaluators the community reports numbers with,
``multiview_detector/evaluation/pyeval/CLEAR_MOD_HUN.py`` + ``evaluateDetection.py`` of
hou-yz/MVDeTr (commit d2335cd / 8250b45) and of hou-yz/MVDet (32554fb; TrackTacular's
``evaluation/mod.py`` is MVDet's), ports of the MATLAB devkit's CLEAR_MOD_HUN.m. What they do:
  - the frames are those with at least one prediction (``frames = unique(det[:, 0])``),
    renumbered 0..k-1 in frame order; a frame with ground truth but no prediction is skipped, so
    its people are never counted as missed;
  - the frame loop runs to ``F = max(renumbered gt frame) + 1``: a prediction frame without ground
    truth before the last frame that has ground truth counts its predictions as false positives,
    one after it is dropped;
  - cost ``d``, set to 1e6 where ``d > td`` (td = 20 grid units = 0.5 m), then
    ``linear_sum_assignment``; MVDeTr keeps the assigned pairs with cost ``< 1e6`` (``d <= td``: a
    pair at exactly the threshold IS a match, as in the MATLAB devkit), MVDet keeps ``d < td``;
  - they return ``x if x > 0 else 0`` for MODA, MODP, recall and precision: MODA is clipped at 0
    and an undefined (NaN) value becomes 0; no predictions at all gives all zeros;
  - NOT reproduced: MVDeTr's ``evaluate.py`` unpacks its evaluator's return value in another order
    than ``CLEAR_MOD_HUN`` returns it, so the value it prints as "moda" is the precision; pvhdet
    reports each quantity under its own name.
``compat="mvdetr"`` / ``"mvdet"`` reproduce those evaluators number for number; the default
counts every frame (a frame without predictions has misses, predictions in a frame without ground
truth are false positives) and does not clip.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np
import torch
from scipy.optimize import linear_sum_assignment
from torch import Tensor
from torchmetrics import Metric
from torchmetrics.utilities import dim_zero_cat

from pvhdet.frame_ids import MAX_FRAME_ID

COMPAT = {"mvdetr": True, "mvdet": False}  # reference evaluator -> is a pair at exactly td a match?

# Columns of one per-frame row in the ``rows`` state.
FRAME, TP, FP, FN, N_GT, DIST_RATIO, N_PRED = range(7)
ROW_WIDTH = 7
NO_FRAME_ID = -1.0  # rows updated without frame ids: never deduplicated


def match_pairs(pred: np.ndarray, gt: np.ndarray, threshold: float, inclusive: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hungarian matching of one frame: P x 2 predictions to G x 2 ground truth (same units).

    Returns the matched pairs as (ground-truth indices, prediction indices, distances), M each.
    Pairs with ``d > threshold`` are forbidden; among the assignments with the most allowed pairs
    the one of least total distance is taken (as the reference's 1e6 penalty does). A pair at
    exactly ``d == threshold`` counts as a match when ``inclusive`` (MATLAB devkit) and not
    otherwise (MVDet's Python port).
    """
    if len(pred) == 0 or len(gt) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    dist = np.linalg.norm(gt[:, None, :] - pred[None, :, :], axis=-1)  # G x P
    allowed = dist <= threshold
    penalty = (min(dist.shape) + 1) * threshold + 1.0  # exceeds any sum of allowed distances
    rows, cols = linear_sum_assignment(np.where(allowed, dist, penalty))
    d = dist[rows, cols]
    keep = d <= threshold if inclusive else d < threshold
    return rows[keep], cols[keep], d[keep]


def match_frame(pred: np.ndarray, gt: np.ndarray, threshold: float, inclusive: bool = True) -> tuple[int, float]:
    """:func:`match_pairs` as (TP, sum over matches of ``1 - d / threshold``)."""
    _, _, d = match_pairs(pred, gt, threshold, inclusive)
    return len(d), float(np.sum(1.0 - d / threshold))


def _as_points(points: Tensor | np.ndarray, what: str) -> np.ndarray:
    """One frame's N x 2 positions -> float64 numpy; ValueError for a bad shape or non-finite value."""
    if isinstance(points, Tensor):
        points = points.detach().cpu().double().numpy()
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"{what} must be N x 2 ground positions, got shape {points.shape}")
    if not np.isfinite(points).all():
        raise ValueError(f"{what} contains non-finite positions")
    return points


class MODA(Metric):
    """CLEAR MOD detection metrics over frames; ``compute()`` returns a dict of tensors.

    Keys: ``moda``, ``modp``, ``precision``, ``recall`` (percent, float32) and ``tp``, ``fp``,
    ``fn``, ``n_gt`` (int64). ``threshold_m`` is the matching radius in the units of the positions
    (metres for pvhdet); a pair at exactly the threshold is a match (``d <= threshold``) except in
    ``compat="mvdet"`` mode.

    Default (``compat=None``): every updated frame counts, including frames without predictions
    (their people are misses) and frames without ground truth (their predictions are false
    positives). Undefined values: with no ground truth at all, ``moda`` and ``recall`` are NaN
    (MODA = 1 - (FP+FN)/0 has no value; 0 would rank 10 false alarms the same as none); with no
    true positive ``modp`` is 0; with no prediction ``precision`` is 0.

    ``compat="mvdetr"`` or ``"mvdet"`` reproduces that reference evaluator (module docstring):
    only frames with at least one prediction count, up to the last of them that has ground truth;
    ``mvdet`` does not match a pair at exactly the threshold; each of the four percentages is
    ``x if x > 0 else 0`` (MODA clipped at 0, NaN -> 0).

    State: one row per frame, (frame_id, tp, fp, fn, n_gt, sum(1 - d/t), n_pred), kept flat in the
    list state ``rows`` with ``dist_reduce_fx="cat"`` (1-D float32 so that DDP's gather, which pads
    ranks without data with an empty 1-D tensor of the metric dtype, always lines up). Under DDP
    the rows of all processes are gathered and ``compute()`` keeps ONE row per frame id (the first
    seen), so the frames that DistributedSampler repeats to pad the last batch count once; it
    warns if two rows of the same frame disagree. Frame ids must be integers in [0, 2**24). Without
    ``frame_ids`` the rows carry no id and are never deduplicated: every update counts, so padded
    duplicates under DDP are counted twice (pass frame ids there).
    """

    is_differentiable = False
    higher_is_better = True
    full_state_update = False

    def __init__(self, threshold_m: float = 0.5, compat: str | None = None, **kwargs) -> None:
        super().__init__(**kwargs)
        if not threshold_m > 0:
            raise ValueError(f"threshold_m must be > 0, got {threshold_m}")
        if compat is not None and compat not in COMPAT:
            raise ValueError(f"compat must be None or one of {sorted(COMPAT)}, got {compat!r}")
        self.threshold_m = float(threshold_m)
        self.compat = compat
        self.add_state("rows", default=[], dist_reduce_fx="cat")

    def update(
        self,
        preds: Sequence[Tensor | np.ndarray],
        targets: Sequence[Tensor | np.ndarray],
        frame_ids: Tensor | Sequence[int] | None = None,
    ) -> None:
        """Add frames: ``preds[i]`` (Ni x 2) and ``targets[i]`` (Mi x 2) are frame i's positions."""
        if len(preds) != len(targets):
            raise ValueError(f"got {len(preds)} prediction frames but {len(targets)} target frames")
        if frame_ids is None:
            ids = np.full(len(preds), NO_FRAME_ID)
        else:
            ids = np.asarray(frame_ids.cpu() if isinstance(frame_ids, Tensor) else frame_ids).reshape(-1)
            if len(ids) != len(preds):
                raise ValueError(f"got {len(ids)} frame ids for {len(preds)} frames")
            if not (np.all(ids == np.round(ids)) and np.all(ids >= 0) and np.all(ids < MAX_FRAME_ID)):
                raise ValueError(f"frame ids must be integers in [0, {MAX_FRAME_ID}), got {ids.tolist()}")
        rows = np.zeros((len(preds), ROW_WIDTH))
        for i, (pred, gt) in enumerate(zip(preds, targets)):
            pred, gt = _as_points(pred, f"preds[{i}]"), _as_points(gt, f"targets[{i}]")
            tp, dist_ratio = match_frame(pred, gt, self.threshold_m, inclusive=COMPAT.get(self.compat, True))
            rows[i] = (ids[i], tp, len(pred) - tp, len(gt) - tp, len(gt), dist_ratio, len(pred))  # FRAME .. N_PRED
        self.rows.append(torch.as_tensor(rows.reshape(-1), dtype=self.dtype, device=self.device))

    def frame_rows(self) -> np.ndarray:
        """The rows that count, F x 7 float64: deduplicated by frame id, filtered in compat mode
        (frames with predictions, in frame order, up to the last of them with ground truth)."""
        state = self.rows
        if isinstance(state, list):
            state = dim_zero_cat(state) if state else torch.zeros(0)
        rows = state.detach().cpu().double().numpy().reshape(-1, ROW_WIDTH)
        rows = _unique_frames(rows)
        if self.compat is not None:
            rows = rows[rows[:, N_PRED] >= 1]
            rows = rows[np.argsort(rows[:, FRAME], kind="stable")]
            with_gt = np.nonzero(rows[:, N_GT] >= 1)[0]
            rows = rows[: with_gt[-1] + 1] if len(with_gt) else rows[:0]
        return rows

    def compute(self) -> dict[str, Tensor]:
        """Totals over the counted frames and the four percentages (see the class docstring)."""
        scores, counts = scores_of_rows(self.frame_rows(), clip=self.compat is not None)
        out = {name: torch.tensor(value, dtype=torch.float32) for name, value in scores.items()}
        return out | {name: torch.tensor(value, dtype=torch.int64) for name, value in counts.items()}


def scores_of_sums(sums: np.ndarray) -> dict[str, np.ndarray]:
    """MODA, MODP, precision and recall (percent) of per-frame rows summed over frames: ``sums`` is
    ... x 7 (the columns of :data:`FRAME` .. :data:`N_PRED`, any leading shape, e.g. one sum per
    bootstrap draw), each score an array of the leading shape. Undefined values as in :class:`MODA`:
    NaN MODA and recall without ground truth, 0 MODP without matches, 0 precision without predictions."""
    tp, fp, fn, n_gt, dist_ratio = (sums[..., c] for c in (TP, FP, FN, N_GT, DIST_RATIO))
    with np.errstate(divide="ignore", invalid="ignore"):
        return {
            "moda": np.where(n_gt > 0, 100.0 * (1.0 - (fp + fn) / n_gt), math.nan),
            "modp": np.where(tp > 0, 100.0 * dist_ratio / tp, 0.0),
            "precision": np.where(tp + fp > 0, 100.0 * tp / (tp + fp), 0.0),
            "recall": np.where(n_gt > 0, 100.0 * tp / n_gt, math.nan),
        }


def scores_of_rows(rows: np.ndarray, clip: bool = False) -> tuple[dict[str, float], dict[str, int]]:
    """MODA, MODP, precision, recall (percent) and the TP/FP/FN/N_gt totals of per-frame rows
    (F x 7, the columns of :data:`FRAME` .. :data:`N_PRED`); ``clip``: the reference tools'
    ``x if x > 0 else 0``. Undefined values as in :class:`MODA` (:func:`scores_of_sums`)."""
    sums = np.asarray(rows, dtype=np.float64).sum(axis=0)
    sums[[TP, FP, FN, N_GT]] = np.round(sums[[TP, FP, FN, N_GT]])
    scores = {name: float(value) for name, value in scores_of_sums(sums).items()}
    if clip:
        scores = {name: value if value > 0 else 0.0 for name, value in scores.items()}
    return scores, {"tp": int(sums[TP]), "fp": int(sums[FP]), "fn": int(sums[FN]), "n_gt": int(sums[N_GT])}


def _unique_frames(rows: np.ndarray) -> np.ndarray:
    """Keep the first row of each frame id >= 0 and every id-less row; warn on disagreeing duplicates."""
    with_id = rows[:, FRAME] >= 0
    ided = rows[with_id]
    _, first = np.unique(ided[:, FRAME], return_index=True)
    kept = ided[np.sort(first)]
    lookup = dict(zip(kept[:, FRAME], kept))
    if len(kept) < len(ided) and not all(np.allclose(row, lookup[row[FRAME]]) for row in ided):
        warnings.warn("MODA: rows of the same frame id disagree; counting the first of each", stacklevel=3)
    return np.concatenate([kept, rows[~with_id]])
