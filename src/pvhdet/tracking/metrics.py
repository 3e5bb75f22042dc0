"""MOT metrics of ground-plane tracks on ground distance: HOTA, CLEAR MOT and IDF1, by TrackEval.

TrackEval's metric classes (``trackeval.metrics.HOTA``, ``CLEAR``, ``Identity``) are called
directly on one sequence's data: ids per frame and a gt x track similarity per frame. With ``d``
the ground distance in metres between a ground-truth person and a track point and ``t`` the
match threshold (``threshold_m``, 1 m by default):

- CLEAR (MOTA, MOTP, IDSW, MT/PT/ML, TP/FP/FN) and Identity (IDF1, IDP, IDR) get
  ``sim = 1 - d / (2 t)`` where ``d <= t`` and 0 beyond, with their similarity threshold 0.5.
  A pair can match iff ``d <= t`` exactly: ``d <= t`` gives ``sim >= 0.5`` in floating point
  too, and ``d > t`` gives 0. Among the possible matches CLEAR prefers continuing the previous
  frame's pairs, then the largest summed similarity (least summed distance).
- HOTA (and DetA, AssA) gets ``sim = max(0, 1 - d / t)``. HOTA averages over the localisation
  thresholds alpha = 0.05, 0.10, ..., 0.95 with a match needing ``sim >= alpha``, i.e.
  ``d <= (1 - alpha) t``: from 0.95 m down to 0.05 m. Its values are these averages.

Outputs (``mot_metrics``), ratios in [0, 1] (MOTA can be negative), counts as floats:
``MOTA = 1 - (FN + FP + IDSW) / num_gt_dets``; ``MOTP_m``, the mean ground distance of the
CLEAR matches in metres (lower is better; NaN without matches); ``IDSW``, ID switches (a
person matched to a different track id than at its previous match); ``MT`` / ``PT`` / ``ML``,
people matched in more than 80 % / 20 % to 80 % / less than 20 % of their frames (TrackEval's
rule); ``IDF1 = 2 IDTP / (num_gt_dets + num_pred_dets)`` after the best one-to-one id mapping.

Why 1 m: the multi-view tracking results reported on Wildtrack and MultiviewX by EarlyBird
and TrackTacular (T. Teepe et al.) are computed with py-motmetrics on ground distance with
``max_d2=1`` in squared metres (positions in 2.5 cm grid cells, times 0.025 = metres):

    tteepe/EarlyBird, EarlyBird/evaluation/mot_bev.py line 14 (commit fd66dd7):
        C = mm.distances.norm2squared_matrix(gt_dets[:, 1:3]  * 0.025 , t_dets[:, 1:3]  * 0.025, max_d2=1)  # format: gt, t
    tteepe/TrackTacular, WorldTrack/evaluation/mot_bev.py line 17 (commit 2ba2fad):
        C = mm.distances.norm2squared_matrix(gt_dets[:, 1:3] * scale, dt_dets[:, 1:3] * scale, max_d2=1)
    with, in WorldTrack/world_track.py (on_test_epoch_end):
        scale = 1 if self.X == 150 else 0.025  # HACK

motmetrics then drops pairs with ``d^2 > max_d2`` (``C[C > max_d2] = np.nan``), so a pair at
exactly 1 m can match, as here. Compared with their numbers: motmetrics 1.4.0 on the same tracks
(the Wildtrack check of tests/test_tracking.py) gives the same IDF1 (0.8358), MOTA 0.8598 for
TrackEval's 0.8599, and 177 ID switches for TrackEval's 190 (the two match and count switches
slightly differently).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

import numpy as np

from pvhdet.tracking.tracker import TrackPoint

TRACKEVAL_MISSING = (
    "MOT metrics need TrackEval, an optional dependency: pip install --no-deps 'trackeval>=1.3' tabulate pycocotools "
    "(--no-deps keeps trackeval's GUI OpenCV, which would replace pvhdet's headless one, out; `make install` does this)"
)


def _trackeval_metrics():
    """TrackEval's HOTA, CLEAR and Identity classes, or an ImportError saying how to install it."""
    try:
        from trackeval.metrics import CLEAR, HOTA, Identity
    except ImportError as exc:
        raise ImportError(f"{TRACKEVAL_MISSING} ({exc})") from None
    return HOTA, CLEAR, Identity


FrameTracks = tuple[np.ndarray, np.ndarray]  # ids (N,) integers, xy (N x 2) world metres
NO_TRACKS: FrameTracks = (np.zeros(0, np.int64), np.zeros((0, 2)))


def frame_tracks(points: Iterable[TrackPoint]) -> dict[int, FrameTracks]:
    """Track points grouped by frame, in the form :func:`mot_metrics` takes."""
    rows: dict[int, list[TrackPoint]] = {}
    for p in points:
        rows.setdefault(p.frame, []).append(p)
    return {frame: (np.array([p.track_id for p in ps], np.int64), np.array([(p.x_m, p.y_m) for p in ps], np.float64)) for frame, ps in rows.items()}


def mot_metrics(
    gt: Mapping[int, FrameTracks],
    pred: Mapping[int, FrameTracks],
    frames: Iterable[int] | None = None,
    threshold_m: float = 1.0,
) -> dict[str, float]:
    """HOTA, CLEAR MOT and identity metrics of ``pred`` against ``gt`` over one sequence.

    ``gt`` and ``pred`` map a frame to (ids, xy); ids are unique within a frame. The sequence is
    ``frames`` in increasing order (default: every frame of ``gt`` or ``pred``); a frame missing
    from ``pred`` has no tracks, one missing from ``gt`` no people. See the module docstring for
    the matching rule and the outputs. TrackEval's identity matching builds two square matrices
    of side num_gt_ids + num_pred_ids: ~1.3 GB and seconds for 9,000 ids in all.
    """
    if not threshold_m > 0:
        raise ValueError(f"threshold_m must be > 0, got {threshold_m}")
    HOTA, CLEAR, Identity = _trackeval_metrics()
    frames = sorted(set(gt) | set(pred) if frames is None else set(frames))
    gt_t = [_checked(gt.get(f, NO_TRACKS), "gt", f) for f in frames]
    pred_t = [_checked(pred.get(f, NO_TRACKS), "pred", f) for f in frames]
    dist = [np.linalg.norm(g[1][:, None, :] - p[1][None, :, :], axis=-1) for g, p in zip(gt_t, pred_t)]  # N_t x M_t

    gt_ids, num_gt_ids = _renumber([g[0] for g in gt_t])
    pred_ids, num_pred_ids = _renumber([p[0] for p in pred_t])
    num_gt_dets, num_pred_dets = sum(len(ids) for ids in gt_ids), sum(len(ids) for ids in pred_ids)

    # TrackEval's per-sequence data; the two similarities are explained in the module docstring.
    matchable = {
        "num_timesteps": len(frames),
        "num_gt_ids": num_gt_ids,
        "num_tracker_ids": num_pred_ids,
        "gt_ids": gt_ids,
        "tracker_ids": pred_ids,
        "similarity_scores": [np.where(d <= threshold_m, 1.0 - d / (2 * threshold_m), 0.0) for d in dist],
        "num_gt_dets": num_gt_dets,
        "num_tracker_dets": num_pred_dets,
    }
    graded = {**matchable, "similarity_scores": [np.maximum(0.0, 1.0 - d / threshold_m) for d in dist]}
    clear = CLEAR({"THRESHOLD": 0.5, "PRINT_CONFIG": False}).eval_sequence(matchable)
    identity = Identity({"THRESHOLD": 0.5, "PRINT_CONFIG": False}).eval_sequence(matchable)
    hota = HOTA().eval_sequence(graded)

    tp = int(clear["CLR_TP"])
    return {
        "HOTA": float(np.mean(hota["HOTA"])),
        "DetA": float(np.mean(hota["DetA"])),
        "AssA": float(np.mean(hota["AssA"])),
        "MOTA": float(clear["MOTA"]),
        "MOTP_m": 2 * threshold_m * (1.0 - float(clear["MOTP"])) if tp else float("nan"),
        "IDF1": float(identity["IDF1"]),
        "IDP": float(identity["IDP"]),
        "IDR": float(identity["IDR"]),
        "IDSW": float(clear["IDSW"]),
        "MT": float(clear["MT"]),
        "PT": float(clear["PT"]),
        "ML": float(clear["ML"]),
        "TP": float(tp),
        "FP": float(clear["CLR_FP"]),
        "FN": float(clear["CLR_FN"]),
        "num_gt_dets": float(num_gt_dets),
        "num_pred_dets": float(num_pred_dets),
        "num_gt_ids": float(num_gt_ids),
        "num_pred_ids": float(num_pred_ids),
        "num_frames": float(len(frames)),
    }


def _checked(tracks: FrameTracks, side: str, frame: int) -> FrameTracks:
    """(ids, xy) as int64 (N,) and float64 N x 2, or ValueError naming the side and frame."""
    ids = np.asarray(tracks[0]).reshape(-1)
    xy = np.asarray(tracks[1], dtype=np.float64)
    xy = xy.reshape(0, 2) if xy.size == 0 else xy
    if xy.ndim != 2 or xy.shape[1] != 2 or len(xy) != len(ids):
        raise ValueError(f"{side} frame {frame}: need N ids and N x 2 xy, got {ids.shape} and {xy.shape}")
    if len(ids) and not np.issubdtype(ids.dtype, np.integer):
        raise ValueError(f"{side} frame {frame}: ids must be integers, got {ids.dtype}")
    if len(np.unique(ids)) != len(ids):
        raise ValueError(f"{side} frame {frame}: ids repeat within the frame: {sorted(ids.tolist())}")
    if not np.isfinite(xy).all():
        raise ValueError(f"{side} frame {frame}: positions must be finite")
    return ids.astype(np.int64), xy


def _renumber(ids_per_frame: list[np.ndarray]) -> tuple[list[np.ndarray], int]:
    """The ids as 0..K-1 in order of value (TrackEval indexes arrays with them), and K."""
    values = np.unique(np.concatenate([np.zeros(0, np.int64), *ids_per_frame]))
    return [np.searchsorted(values, ids) for ids in ids_per_frame], len(values)
