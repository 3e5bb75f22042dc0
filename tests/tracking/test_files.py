"""The tracks files (pvhdet.tracking.files): round trips and errors naming the file."""

from __future__ import annotations

import json

import pytest

from pvhdet.errors import DatasetError
from pvhdet.tracking import TrackPoint, read_tracks_csv, read_tracks_json, write_tracks_csv, write_tracks_json

POINTS = [
    TrackPoint(0, 1, 1.25, -3.5, 0.9),
    TrackPoint(0, 2, 4.0, 7.1234, 0.55),
    TrackPoint(10, 1, 1.5, -3.25, 0.875),
]


def test_tracks_csv_round_trip(tmp_path):
    path = tmp_path / "tracks.csv"
    write_tracks_csv(path, POINTS)
    assert path.read_text().splitlines() == [
        "frame,track_id,x_m,y_m,score",
        "0,1,1.2500,-3.5000,0.9000",
        "0,2,4.0000,7.1234,0.5500",
        "10,1,1.5000,-3.2500,0.8750",
    ]
    assert read_tracks_csv(path) == POINTS


def test_tracks_json_round_trip(tmp_path):
    path = tmp_path / "tracks.json"
    write_tracks_json(path, POINTS, frames=[0, 5, 10])
    records = json.loads(path.read_text())
    assert [r["frame"] for r in records] == [0, 5, 10]
    assert records[1] == {"frame": 5, "tracks": []}  # a frame without tracks
    assert records[0]["tracks"][1] == {"track_id": 2, "x_m": 4.0, "y_m": 7.1234, "score": 0.55}
    assert read_tracks_json(path) == POINTS


def test_malformed_tracks_files(tmp_path):
    path = tmp_path / "tracks.csv"
    path.write_text("frame,track_id,x_m,y_m,score\n0,-1,0,0,1\n")
    with pytest.raises(DatasetError, match="line 2: track_id must be >= 0"):
        read_tracks_csv(path)
    path = tmp_path / "tracks.json"
    path.write_text('[{"frame": 0, "tracks": [{"track_id": 1, "x_m": "a", "y_m": 0, "score": 1}]}]')
    with pytest.raises(DatasetError, match="record 0 \\(frame 0\\), track 0: x_m must be a finite number"):
        read_tracks_json(path)
