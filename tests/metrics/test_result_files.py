"""Reference-format result files: writing, reading, malformed lines, and their evaluation by hand-worked cases
(empty frames in the middle and at the end, both modes)."""

from __future__ import annotations

import numpy as np
import pytest

from pvhdet.geometry import WorldGrid
from pvhdet.metrics import evaluate_files, read_reference, write_reference
from tests.metrics.scores import check

WILDTRACK = WorldGrid(origin=(-3.0, -9.0), cell=0.025, nx=480, ny=1440)


def test_write_read_round_trip(tmp_path):
    path = tmp_path / "test.txt"
    # node (100, 200) is at (-0.5, -4.0) m and is written as integers; (-0.49, -3.99) m is 0.4
    # nodes further on both axes and keeps that fraction
    xys = [np.array([[-0.5, -4.0], [-0.49, -3.99]]), np.zeros((0, 2)), np.array([[0.0, 0.0]])]
    write_reference(path, [1800, 1805, 1810], xys, WILDTRACK)
    assert path.read_text() == "1800 100 200\n1800 100.400 200.400\n1810 120 360\n"
    got = read_reference(path)
    assert sorted(got) == [1800, 1810]
    np.testing.assert_allclose(got[1800], [[100, 200], [100.4, 200.4]])
    np.testing.assert_array_equal(got[1810], [[120, 360]])


def test_evaluate_files_by_hand(tmp_path):
    gt, pred = tmp_path / "gt.txt", tmp_path / "pred.txt"
    gt.write_text("1800 100 200\n1800 300 400\n\n1805 50 60\n")
    # frame 1800: (100, 210) is 10 nodes = 0.25 m from (100, 200) -> ratio 0.5; (312, 416) is
    # hypot(12, 16) = 20 nodes = exactly 0.5 m from (300, 400) -> ratio 0. Frame 1805: nothing.
    pred.write_text("1800 100 210\n1800 312 416\n")
    # default: TP 2, FN 1, N_gt 3 -> MODA 66.67, MODP (0.5 + 0) / 2 = 25, precision 100, recall 66.67
    r = evaluate_files(pred, gt)
    check(r, tp=2, fp=0, fn=1, n_gt=3, moda=200 / 3, modp=25, precision=100, recall=200 / 3)
    # compat mvdet: only frame 1800 (N_gt 2) and the 0.5 m pair is no match: TP 1, FP 1, FN 1
    # -> MODA 1 - 2/2 = 0, MODP 0.5 / 1 = 50, precision 50, recall 50
    r = evaluate_files(pred, gt, compat="mvdet")
    check(r, tp=1, fp=1, fn=1, n_gt=2, moda=0, modp=50, precision=50, recall=50)


EMPTY_FRAMES_GT = "10 100 100\n10 200 200\n25 400 400\n30 300 300\n"


EMPTY_FRAMES_PRED = "10 100 105\n20 500 500\n30 300 320\n40 700 700\n"


def test_empty_frames_in_the_middle_and_at_the_end(tmp_path):
    gt, pred, frames = tmp_path / "gt.txt", tmp_path / "test.txt", tmp_path / "frames.txt"
    gt.write_text(EMPTY_FRAMES_GT)
    pred.write_text(EMPTY_FRAMES_PRED)
    frames.write_text("10\n20\n25\n30\n40\n50\n")  # 50 is empty in both files
    # default, every frame: TP 2 (f10, f30), FP 2 (f20, f40), FN 2 (f10, f25), N_gt 4
    # -> MODA 1 - 4/4 = 0, MODP (0.75 + 0) / 2 = 37.5, precision 2/4 = 50, recall 2/4 = 50
    for frame_list in (frames, None):  # the union of the files' frames gives the same frames that count
        r = evaluate_files(pred, gt, frame_list)
        check(r, tp=2, fp=2, fn=2, n_gt=4, moda=0, modp=37.5, precision=50, recall=50)
    assert r["pred_frames_without_gt"] == 2
    # mvdetr: frames with predictions 10, 20, 30, 40; the loop ends at the last with gt (30), so
    # f40 is dropped and f25 skipped: TP 2, FP 1 (f20), FN 1 (f10), N_gt 3
    # -> MODA 1 - 2/3 = 33.33, MODP 37.5, precision 2/3, recall 2/3
    r = evaluate_files(pred, gt, compat="mvdetr")
    check(r, tp=2, fp=1, fn=1, n_gt=3, moda=100 / 3, modp=37.5, precision=200 / 3, recall=200 / 3)
    assert r["frames"] == 3
    # mvdet: the same frames, but the f30 pair at exactly 20 is no match: TP 1, FP 2, FN 2, N_gt 3
    # -> MODA 1 - 4/3 = -33.3, clipped to 0; MODP 0.75 / 1 = 75; precision 1/3; recall 1/3
    r = evaluate_files(pred, gt, compat="mvdet")
    check(r, tp=1, fp=2, fn=2, n_gt=3, moda=0, modp=75, precision=100 / 3, recall=100 / 3)


def test_evaluate_files_rejects_frames_off_the_frame_list(tmp_path):
    gt, pred, frames = tmp_path / "gt.txt", tmp_path / "pred.txt", tmp_path / "frames.txt"
    gt.write_text("1800 100 200\n")
    pred.write_text("1800 100 200\n40 1 2\n")
    frames.write_text("1800\n")
    with pytest.raises(ValueError, match=r"pred\.txt.*\[40\].*frames\.txt"):
        evaluate_files(pred, gt, frames)
    with pytest.raises(ValueError, match="compat"):
        evaluate_files(pred, gt, frames, compat="mvdetr")


@pytest.mark.parametrize("line", ["1800 100", "1800 100 200 0.9", "18.5 100 200", "1800 abc 200", "1800 nan 2"])
def test_malformed_file_names_file_and_line(tmp_path, line):
    path = tmp_path / "bad.txt"
    path.write_text("1800 1 2\n" + line + "\n")
    with pytest.raises(ValueError, match=r"bad\.txt: line 2: "):
        read_reference(path)
