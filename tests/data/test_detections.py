"""The detections files (pvhdet.data.detections) and the frame clock (pvhdet.data.formats.FrameClock)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pvhdet.data.detections import read_detections, stored_frame_rate, write_detections
from pvhdet.data.formats import MULTIVIEWX, WILDTRACK, FrameClock
from pvhdet.errors import DatasetError


def test_read_detections(tmp_path):
    path = tmp_path / "detections.csv"
    path.write_text("frame,x_m,y_m,grid_x,grid_y,score\n0,1.0,2.0,160,440,0.9\n10,-1.5,0.25,60,370,0.6\n0,3.0,4.0,240,520,0.7\n")
    frames = read_detections(path, frames=[0, 5, 10])
    assert [d.frame for d in frames] == [0, 5, 10]
    np.testing.assert_array_equal(frames[0].xy, [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(frames[0].scores, [0.9, 0.7])
    assert frames[1].xy.shape == (0, 2)  # no line: no detections
    np.testing.assert_array_equal(frames[2].xy, [[-1.5, 0.25]])


def test_write_then_read_keeps_frames_positions_scores_and_rate(tmp_path):
    xys = [np.array([[1.0, 2.0], [-0.5, 20.125]]), np.zeros((0, 2)), np.array([[3.0, 4.0]])]
    scores = [np.array([0.9, 0.45]), np.zeros(0), np.array([1.0])]
    count = write_detections(tmp_path, [0, 5, 10], xys, scores, WILDTRACK.grid, frame_rate=10.0)
    assert count == 3
    back = read_detections(tmp_path / "detections.csv", frames=[0, 5, 10])
    for d, xy, s in zip(back, xys, scores):
        np.testing.assert_allclose(d.xy, xy)
        np.testing.assert_allclose(d.scores, s)
    # grid columns: Wildtrack's positionID grid starts at (-3, -9) m with 2.5 cm cells
    assert json.loads((tmp_path / "detections.json").read_text())[0]["detections"][0]["grid_x"] == pytest.approx((1.0 + 3.0) / 0.025)
    assert stored_frame_rate(tmp_path / "detections.csv") == 10.0
    write_detections(tmp_path / "no_rate", [0], xys[:1], scores[:1], WILDTRACK.grid)
    assert stored_frame_rate(tmp_path / "no_rate" / "detections.csv") is None


@pytest.mark.parametrize("text", ["fast\n", "0\n", "-2\n", "inf\n"])
def test_a_bad_stored_frame_rate_names_its_file(tmp_path, text):
    (tmp_path / "frame_rate.txt").write_text(text)
    with pytest.raises(DatasetError, match="frame_rate.txt"):
        stored_frame_rate(tmp_path / "detections.csv")


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("frame,x_m,y_m,score\n0,1,2,0.5\n", "line 1: expected the header"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4,0.5\n0,1,abc,3,4,0.5\n", "line 3: y_m must be a number"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4\n", "line 2: expected 6 fields"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n\n1.5,1,2,3,4,0.5\n", "line 3: frame must be an integer"),
        ("frame,x_m,y_m,grid_x,grid_y,score\n0,1,2,3,4,nan\n", "line 2: score must be finite"),
    ],
)
def test_malformed_detections_name_file_and_line(tmp_path, text, problem):
    path = tmp_path / "detections.csv"
    path.write_text(text)
    with pytest.raises(DatasetError) as info:
        read_detections(path)
    assert str(path) in str(info.value)
    assert problem in str(info.value)


def test_frame_clock_takes_the_first_known_rate():
    assert FrameClock.first_known(None, 2.0, 10.0, source="x", hint="h").time_of(3) == 1.5
    assert FrameClock.first_known(None, None, 10.0, source="x", hint="h").time_of(3) == pytest.approx(0.3)
    # Wildtrack numbers 10 fps frames and annotates every 5th; MultiviewX annotates every frame at 2 fps
    assert WILDTRACK.time_of(1800) - WILDTRACK.time_of(1795) == pytest.approx(0.5)
    assert MULTIVIEWX.time_of(11) - MULTIVIEWX.time_of(10) == pytest.approx(0.5)
    with pytest.raises(DatasetError, match="detections.csv: the frame rate is unknown: give frame_rate"):
        FrameClock.first_known(None, None, source="detections.csv", hint="give frame_rate=<n>")
    with pytest.raises(DatasetError, match="positive"):
        FrameClock.first_known(0.0, 10.0, source="x", hint="h")
