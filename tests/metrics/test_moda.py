"""The MODA metric on hand-worked frames, its compatibility modes and its DDP behaviour.

Conventions in the comments: t = 0.5 m; MODA = 1 - (FP + FN) / N_gt, MODP = sum(1 - d/t) / TP,
precision = TP / (TP + FP), recall = TP / N_gt, in percent."""

from __future__ import annotations

import json
import math
import os
import socket

import numpy as np
import pytest
import torch
import torch.distributed as dist
import torch.multiprocessing as mp

from pvhdet.metrics import MODA
from pvhdet.metrics.moda import match_pairs
from tests.metrics.scores import check


def pts(*xy: tuple[float, float]) -> torch.Tensor:
    return torch.tensor(xy, dtype=torch.float64).reshape(-1, 2)


NONE = pts()


def scores(preds, gts, frame_ids=None, **kwargs) -> dict[str, float]:
    metric = MODA(**kwargs)
    metric.update(preds, gts, frame_ids)
    return {k: v.item() for k, v in metric.compute().items()}


def test_perfect():
    # 2 gt, 2 exact predictions: TP 2, FP 0, FN 0 -> MODA 100, MODP (1 + 1) / 2 = 100.
    r = scores([pts((0, 0), (2, 0))], [pts((0, 0), (2, 0))])
    check(r, tp=2, fp=0, fn=0, n_gt=2, moda=100, modp=100, precision=100, recall=100)


def test_one_false_positive():
    # gt (0,0), (2,0); preds (0.1,0) [d 0.1], (2,0) [d 0], (5,5) [unmatched]: TP 2, FP 1, FN 0.
    # MODA 1 - 1/2 = 50; MODP ((1 - 0.2) + 1) / 2 = 90; precision 2/3; recall 100.
    r = scores([pts((0.1, 0), (2, 0), (5, 5))], [pts((0, 0), (2, 0))])
    check(r, tp=2, fp=1, fn=0, moda=50, modp=90, precision=200 / 3, recall=100)


def test_one_false_negative():
    # gt (0,0), (2,0); pred (0,0.2) [d 0.2 to the first]: TP 1, FN 1. MODA 50, MODP 1 - 0.4 = 60.
    r = scores([pts((0, 0.2))], [pts((0, 0), (2, 0))])
    check(r, tp=1, fp=0, fn=1, moda=50, modp=60, precision=100, recall=50)


def test_exactly_at_threshold_matches_except_in_mvdet_compat():
    # d = 0.5 exactly. Default and mvdetr (d <= t, like the MATLAB devkit): TP 1 -> MODA 100, MODP 0.
    # compat mvdet (d < t, MVDet pyeval): TP 0, FP 1, FN 1 -> MODA 1 - 2/1 = -100, clipped to 0.
    check(scores([pts((0.5, 0))], [pts((0, 0))]), tp=1, fp=0, fn=0, moda=100, modp=0, precision=100)
    check(scores([pts((0.5, 0))], [pts((0, 0))], compat="mvdetr"), tp=1, fp=0, fn=0, moda=100, modp=0, precision=100)
    check(scores([pts((0.5, 0))], [pts((0, 0))], compat="mvdet"), tp=0, fp=1, fn=1, moda=0, modp=0)


def test_just_beyond_threshold_is_no_match():
    # d = 0.5001 > t: TP 0, FP 1, FN 1 -> MODA -100 (not clipped by default), precision 0, recall 0.
    r = scores([pts((0.5001, 0))], [pts((0, 0))])
    check(r, tp=0, fp=1, fn=1, moda=-100, modp=0, precision=0, recall=0)


def test_empty_frames_change_nothing():
    # frame 1 has no gt and no prediction: totals are those of frame 0 alone (TP 1, MODA 100).
    r = scores([pts((1, 1)), NONE], [pts((1, 1)), NONE], frame_ids=[0, 1])
    check(r, tp=1, fp=0, fn=0, n_gt=1, moda=100, modp=100)


def test_no_predictions_at_all():
    # 3 gt over 2 frames, no predictions: TP 0, FN 3 -> MODA 0, MODP 0 (no TP), precision 0, recall 0.
    # compat evaluates no frame at all (none has a prediction): all zero, like pyeval's early return.
    gts = [pts((0, 0), (1, 1)), pts((2, 2))]
    check(scores([NONE, NONE], gts), tp=0, fp=0, fn=3, n_gt=3, moda=0, modp=0, precision=0, recall=0)
    check(scores([NONE, NONE], gts, compat="mvdetr"), n_gt=0, moda=0, modp=0, precision=0, recall=0)


def test_frame_with_predictions_but_no_gt():
    # frame 0: 1 pred, no gt -> FP 1; frame 1: perfect. TP 1, FP 1, FN 0, N_gt 1 -> MODA 0, precision 50.
    r = scores([pts((1, 1)), pts((3, 3))], [NONE, pts((3, 3))], frame_ids=[0, 1])
    check(r, tp=1, fp=1, fn=0, n_gt=1, moda=0, modp=100, precision=50, recall=100)
    # only that frame: N_gt 0 -> MODA and recall undefined (NaN) by default; compat drops a
    # prediction frame after the last frame with ground truth (here: there is none): all zero
    check(scores([pts((1, 1))], [NONE]), fp=1, n_gt=0, moda=math.nan, recall=math.nan, precision=0)
    check(scores([pts((1, 1))], [NONE], compat="mvdetr"), fp=0, moda=0, recall=0)


def test_hungarian_beats_greedy():
    # gt g1 (0,0), g2 (0.8,0); preds p1 (0.35,0), p2 (-0.45,0).
    # d(g1,p1) 0.35, d(g2,p1) 0.45, d(g1,p2) 0.45, d(g2,p2) 1.25 (> t).
    # Greedy nearest-first takes g1-p1 and leaves g2, p2 unmatched (MODA 0); Hungarian takes
    # g1-p2 and g2-p1: TP 2 -> MODA 100, MODP ((1 - 0.9) + (1 - 0.9)) / 2 = 10.
    r = scores([pts((0.35, 0), (-0.45, 0))], [pts((0, 0), (0.8, 0))])
    check(r, tp=2, fp=0, fn=0, moda=100, modp=10)


def test_mvdet_compat_drops_frames_without_predictions():
    # frame 0 perfect (2 gt), frame 1 has 2 gt and no prediction.
    # default: TP 2, FN 2, N_gt 4 -> MODA 50, recall 50. compat: frame 1 dropped -> MODA 100, N_gt 2.
    preds, gts = [pts((0, 0), (2, 0)), NONE], [pts((0, 0), (2, 0)), pts((5, 5), (6, 6))]
    check(scores(preds, gts, [0, 1]), tp=2, fn=2, n_gt=4, moda=50, recall=50)
    check(scores(preds, gts, [0, 1], compat="mvdetr"), tp=2, fn=0, n_gt=2, moda=100, recall=100)


def test_mvdet_compat_clips_moda_at_zero():
    # 1 gt matched, 3 far false positives: MODA 1 - 3/1 = -200 by default, 0 in compat.
    preds, gts = [pts((0, 0), (9, 9), (8, 8), (7, 7))], [pts((0, 0))]
    check(scores(preds, gts), tp=1, fp=3, moda=-200, precision=25)
    check(scores(preds, gts, compat="mvdetr"), tp=1, fp=3, moda=0, precision=25)


def test_duplicate_frame_ids_count_once():
    metric = MODA()
    metric.update([pts((0, 0)), NONE], [pts((0, 0)), pts((4, 4))], frame_ids=torch.tensor([7, 8]))
    metric.update([NONE], [pts((4, 4))], frame_ids=[8])  # the padded repeat of frame 8
    r = {k: v.item() for k, v in metric.compute().items()}
    check(r, tp=1, fn=1, n_gt=2, moda=50)
    # without frame ids nothing can be deduplicated: the repeat counts again
    metric = MODA()
    metric.update([pts((0, 0)), NONE], [pts((0, 0)), pts((4, 4))])
    metric.update([NONE], [pts((4, 4))])
    check({k: v.item() for k, v in metric.compute().items()}, tp=1, fn=2, n_gt=3)


def test_disagreeing_duplicates_warn():
    metric = MODA()
    metric.update([pts((0, 0))], [pts((0, 0))], frame_ids=[3])
    metric.update([NONE], [pts((0, 0))], frame_ids=[3])
    with pytest.warns(UserWarning, match="disagree"):
        r = metric.compute()
    assert r["tp"].item() == 1  # the first row of frame 3 is kept


def test_merged_states_dedup_like_one_metric():
    frames = {0: ([pts((0, 0))], [pts((0, 0.1))]), 1: ([NONE], [pts((1, 1))]), 2: ([pts((3, 3))], [NONE])}
    a, b, single = MODA(), MODA(), MODA()
    for metric, ids in ((a, [0, 1]), (b, [1, 2]), (single, [0, 1, 2])):  # frame 1 is on both a and b
        for i in ids:
            metric.update(*frames[i], frame_ids=[i])
    a.merge_state(b)
    merged, expected = a.compute(), single.compute()
    for name in expected:
        torch.testing.assert_close(merged[name], expected[name], equal_nan=True)
    assert expected["n_gt"].item() == 2 and expected["fp"].item() == 1


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="frames"):
        MODA().update([NONE], [NONE, NONE])
    with pytest.raises(ValueError, match="N x 2"):
        MODA().update([torch.zeros(3)], [NONE])
    with pytest.raises(ValueError, match="non-finite"):
        MODA().update([pts((float("nan"), 0))], [NONE])
    with pytest.raises(ValueError, match="frame ids"):
        MODA().update([NONE], [NONE], frame_ids=[-1])
    with pytest.raises(ValueError, match="threshold"):
        MODA(threshold_m=0)


DDP_FRAMES = {
    0: ([pts((0, 0), (2, 2))], [pts((0, 0.2), (2, 2))]),
    1: ([pts((5, 5))], [pts((5, 5), (7, 7))]),
    2: ([pts((9, 9))], [NONE]),
}


DDP_SPLIT = {0: [0, 1], 1: [2, 1]}


def _ddp_worker(rank: int, port: int, out_path: str) -> None:
    os.environ.update(MASTER_ADDR="127.0.0.1", MASTER_PORT=str(port))
    dist.init_process_group("gloo", rank=rank, world_size=2)
    try:
        full, lopsided = MODA(), MODA()
        for frame in DDP_SPLIT[rank]:
            full.update(*DDP_FRAMES[frame], frame_ids=[frame])
            if rank == 0:
                lopsided.update(*DDP_FRAMES[frame], frame_ids=[frame])
        results = {"full": full.compute(), "lopsided": lopsided.compute()}
        results = {name: {k: v.item() for k, v in r.items()} for name, r in results.items()}
        if rank == 0:
            with open(out_path, "w") as f:
                json.dump(results, f)
    finally:
        dist.destroy_process_group()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.skipif("fork" not in mp.get_all_start_methods() or not dist.is_available(), reason="needs fork + gloo")
def test_ddp_gathers_rows_and_counts_padded_frames_once(tmp_path):
    out = tmp_path / "ddp.json"
    # fork: the children inherit the imported modules (spawn re-imports torch: ~4x slower here)
    mp.start_processes(_ddp_worker, args=(_free_port(), str(out)), nprocs=2, join=True, start_method="fork")
    got = json.loads(out.read_text())
    # union of unique frames {0, 1, 2}: TP 2 + 1, FP 0 + 0 + 1, FN 0 + 1 + 0, N_gt 4
    check(got["full"], tp=3, fp=1, fn=1, n_gt=4, moda=50, precision=75, recall=75)
    # rank 0 alone has frames {0, 1}: TP 3, FP 0, FN 1, N_gt 4
    check(got["lopsided"], tp=3, fp=0, fn=1, n_gt=4, moda=75)


def test_match_pairs_takes_the_most_matches_then_the_least_distance():
    """Hand-worked: a greedy nearest match would give gt 1 the prediction at 0.4 (0.4 away, as far
    as from gt 0) and leave one person unmatched; the most-matches rule pairs both."""
    gt = np.array([[0.0, 0.0], [0.8, 0.0]])
    pred = np.array([[0.4, 0.0], [1.2, 0.0], [9.0, 9.0]])
    g, p, d = match_pairs(pred, gt, threshold=0.5)
    assert sorted(zip(g.tolist(), p.tolist())) == [(0, 0), (1, 1)] and np.allclose(np.sort(d), [0.4, 0.4])
    g, p, d = match_pairs(np.array([[0.5, 0.0]]), gt[:1], threshold=0.5)  # exactly at the threshold
    assert (len(g), len(d)) == (1, 1)
    assert len(match_pairs(np.array([[0.5, 0.0]]), gt[:1], threshold=0.5, inclusive=False)[0]) == 0
    assert len(match_pairs(np.zeros((0, 2)), gt, threshold=0.5)[0]) == 0
