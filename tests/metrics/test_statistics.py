"""Seed statistics and the bootstrap intervals of differences, against hand-worked cases and
simulated studies whose true difference is known."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.metrics import mean_std, paired_difference, read_per_frame, write_per_frame
from pvhdet.metrics.statistics import frame_blocks, hierarchical_difference, seed_difference
from tests.metrics.simulated import Study


def frame_row(frame: int, tp: int, fp: int, fn: int) -> list[float]:
    """One per_frame.csv row: frame, TP, FP, FN, N_gt = TP + FN, MODP sum (unused here), N_pred."""
    return [frame, tp, fp, fn, tp + fn, 0.0, tp + fp]


def test_mean_std_is_the_sample_spread():
    assert mean_std([90.0, 92.0, 94.0]) == pytest.approx((92.0, 2.0))  # sqrt(((-2)^2 + 0 + 2^2) / 2)
    assert mean_std([91.0]) == (91.0, 0.0)


def test_paired_difference_pools_seeds_and_resamples_frames_together():
    # Two frames of 10 people each. Reference: no errors. Run, seed 0: 1 miss on frame 0; seed 1:
    # 1 false positive on frame 1. Pooled over the seeds: 2 errors over 40 people -> MODA 95 vs 100.
    reference = [np.array([frame_row(0, 10, 0, 0), frame_row(1, 10, 0, 0)])] * 2
    runs = [np.array([frame_row(0, 9, 0, 1), frame_row(1, 10, 0, 0)]), np.array([frame_row(1, 10, 1, 0), frame_row(0, 10, 0, 0)])]
    d = paired_difference(runs, reference, "moda", resamples=4000)
    assert d["difference"] == pytest.approx(-5.0)
    # Each draw of the two frames holds 0, 1 or 2 copies of frame 0 (probabilities 1/4, 1/2, 1/4);
    # every draw has 1 error per copy of each frame over 20 people a copy: always 2/40 -> -5.
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((-5.0, -5.0))
    assert d["frames"] == 2


def test_paired_difference_interval_spans_the_frame_draws():
    # Frame 0: the run misses 2 of 10; frame 1: the run is perfect. The draws {0,0}, {0,1}, {1,1}
    # give MODA differences -20, -10 and 0 with probabilities 1/4, 1/2, 1/4, so the 2.5 and 97.5
    # percentiles of 4000 draws are -20 and 0.
    reference = [np.array([frame_row(0, 10, 0, 0), frame_row(1, 10, 0, 0)])]
    runs = [np.array([frame_row(0, 8, 0, 2), frame_row(1, 10, 0, 0)])]
    d = paired_difference(runs, reference, "moda", resamples=4000)
    assert d["difference"] == pytest.approx(-10.0)
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((-20.0, 0.0))


def test_paired_difference_refuses_runs_on_other_frames():
    with pytest.raises(ValueError, match="same frames"):
        paired_difference([np.array([frame_row(0, 1, 0, 0)])], [np.array([frame_row(1, 1, 0, 0)])])


# --- the hierarchical bootstrap: seeds and blocks of frames ---------------------------------------


def rows_of(*frames: tuple[int, int, int, int]) -> np.ndarray:
    """Per-frame rows from (frame, tp, fp, fn) tuples."""
    return np.array([frame_row(*f) for f in frames], dtype=np.float64)


def test_frame_blocks_run_within_a_scene():
    frames = np.array([0, 1, 2, 3, 4, FOLDER_STRIDE, FOLDER_STRIDE + 1, FOLDER_STRIDE + 2])
    assert frame_blocks(frames, 2).tolist() == [0, 0, 1, 1, 2, 3, 3, 4]
    assert frame_blocks(frames, 10).tolist() == [0, 0, 0, 0, 0, 1, 1, 1]  # one block per scene
    assert frame_blocks(frames, 1).tolist() == list(range(8))


def test_hierarchical_interval_spans_the_seed_draws():
    # Two frames of 10 people. Reference: perfect in both seeds. Run, seed 0: one miss in each
    # frame (MODA 90); seed 1: perfect. Every frame draw gives each seed the same MODA, so only the
    # seed draw matters: {0,0} -10, {0,1} -5, {1,1} 0 with probabilities 1/4, 1/2, 1/4.
    reference = {s: rows_of((0, 10, 0, 0), (1, 10, 0, 0)) for s in ("0", "1")}
    runs = {"0": rows_of((0, 9, 0, 1), (1, 9, 0, 1)), "1": rows_of((0, 10, 0, 0), (1, 10, 0, 0))}
    d = hierarchical_difference(runs, reference, "moda", resamples=4000, block_frames=1)
    assert d["difference"] == pytest.approx(-5.0)
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((-10.0, 0.0))
    assert d["seeds_paired"] and d["seeds"] == [2, 2]
    frame_only = paired_difference(list(runs.values()), list(reference.values()), "moda", resamples=4000)
    assert (frame_only["ci_low"], frame_only["ci_high"]) == pytest.approx((-5.0, -5.0))  # the seeds kept: no spread


def test_hierarchical_interval_resamples_blocks_of_consecutive_frames():
    # Six frames of 10 people; the run misses one person in each of frames 0-2, the reference none
    # (two identical seeds each, so the seed draw does not matter). A draw of m "bad" frames gives
    # -100 m / 60. Blocks of 3: two blocks, draws {bad,bad} -10, {bad,good} -5, {good,good} 0 with
    # 1/4, 1/2, 1/4 -> [-10, 0]. Frames one by one: m ~ Binomial(6, 1/2), P(m = 6) = P(m = 0) =
    # 1/64 < 2.5 % < P(m >= 5) = 7/64 -> [-100 * 5/60, -100 * 1/60].
    run = rows_of(*[(f, 9, 0, 1) if f < 3 else (f, 10, 0, 0) for f in range(6)])
    ref = rows_of(*[(f, 10, 0, 0) for f in range(6)])
    runs, reference = {"0": run, "1": run}, {"0": ref, "1": ref}
    blocks = hierarchical_difference(runs, reference, "moda", resamples=4000, block_frames=3)
    assert (blocks["ci_low"], blocks["ci_high"]) == pytest.approx((-10.0, 0.0))
    assert blocks["blocks"] == 2
    single = hierarchical_difference(runs, reference, "moda", resamples=4000, block_frames=1)
    assert (single["ci_low"], single["ci_high"]) == pytest.approx((-500 / 60, -100 / 60))
    # The same frames as two test scenes of three: a block of 10 stops at the scene's end.
    scenes = lambda rows: np.column_stack([np.where(rows[:, 0] < 3, rows[:, 0], FOLDER_STRIDE + rows[:, 0] - 3), rows[:, 1:]])
    split = hierarchical_difference({s: scenes(r) for s, r in runs.items()}, {s: scenes(r) for s, r in reference.items()}, "moda", 4000, 10)
    assert (split["ci_low"], split["ci_high"]) == pytest.approx((-10.0, 0.0)) and split["scenes"] == 2


def test_hierarchical_interval_draws_each_rows_own_seeds_when_they_differ():
    # Reference seed 5 perfect, seed 6 misses one of 10 in both frames; the run is perfect (seeds 0,
    # 1). Not paired: the reference's seed draw gives {5,5} 0, {5,6} +5, {6,6} +10.
    perfect = rows_of((0, 10, 0, 0), (1, 10, 0, 0))
    reference = {"5": perfect, "6": rows_of((0, 9, 0, 1), (1, 9, 0, 1))}
    d = hierarchical_difference({"0": perfect, "1": perfect}, reference, "moda", resamples=4000, block_frames=1)
    assert not d["seeds_paired"]
    assert (d["difference"], d["ci_low"], d["ci_high"]) == pytest.approx((5.0, 0.0, 10.0))


def test_hierarchical_interval_needs_two_seeds_a_side():
    rows = rows_of((0, 10, 0, 0), (1, 10, 0, 0))
    assert hierarchical_difference({"0": rows}, {"0": rows, "1": rows}) is None


def test_hierarchical_interval_covers_a_known_difference_where_the_frame_only_one_does_not():
    # 200 simulated studies (5 seeds a row, 5 scenes of 20 frames) whose true difference is known and
    # whose seed (training) variance dominates: the interval over seeds and frames should hold it
    # about 95 % of the time; the frame-only one, which leaves training variance out, far less often.
    study, rng = Study(), np.random.default_rng(1)
    hits = {"hierarchical": 0, "frame_only": 0}
    trials = 200
    for i in range(trials):
        a, b = study.draw(rng)
        h = hierarchical_difference(a, b, "moda", resamples=400, block_frames=10, seed=i)
        f = paired_difference(list(a.values()), list(b.values()), "moda", resamples=400, seed=i)
        hits["hierarchical"] += h["ci_low"] <= study.true_difference <= h["ci_high"]
        hits["frame_only"] += f["ci_low"] <= study.true_difference <= f["ci_high"]
    assert 0.89 <= hits["hierarchical"] / trials <= 0.99
    assert hits["frame_only"] / trials < 0.85


def test_seed_difference_is_a_paired_t_interval_over_the_common_seeds():
    """Seeds 0-2 on both sides (seed 3 only in the control: left out): differences 2, 3, 2, mean
    7/3, sample std sqrt(1/3), so the half-width is t(0.975, 2 dof) 4.302653 x sqrt(1/3) / sqrt(3)."""
    d = seed_difference({"0": 3.0, "1": 5.0, "2": 4.0}, {"0": 1.0, "1": 2.0, "2": 2.0, "3": 9.0})
    half = 4.302653 * (1 / 3) ** 0.5 / 3**0.5
    assert d["seeds"] == 3 and d["difference"] == pytest.approx(7 / 3)
    assert (d["ci_low"], d["ci_high"]) == pytest.approx((7 / 3 - half, 7 / 3 + half), abs=1e-5)
    assert seed_difference({"0": 1.0}, {"0": 0.0, "1": 2.0}) is None  # one common seed: no interval


def test_per_frame_file_round_trip(tmp_path):
    """write_per_frame keeps the counts as integers and the MODP sum to 1e-6, in the header's column order."""
    rows = np.array([[700003, 5, 1, 2, 7, 4.1234567, 6], [12, 0, 0, 3, 3, 0.0, 0]], dtype=float)
    path = tmp_path / "per_frame.csv"
    write_per_frame(path, rows)
    assert path.read_text().splitlines()[0] == "frame,tp,fp,fn,n_gt,modp_sum,n_pred"
    back = read_per_frame(path)
    np.testing.assert_array_equal(back[:, [0, 1, 2, 3, 4, 6]], rows[:, [0, 1, 2, 3, 4, 6]])
    assert abs(back[0, 5] - 4.1234567) < 1e-6
