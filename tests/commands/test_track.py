"""`pvhdet track` and `pvhdet evaluate-tracks` end to end: on perturbed real Wildtrack annotations
(a detections file), and on a trained checkpoint over a synthetic sequence whose people keep
their identities."""

from __future__ import annotations

import json
import shutil
from itertools import pairwise

import numpy as np
import pytest

from pvhdet.commands.track import names_a_dataset
from pvhdet.data.detections import write_detections
from pvhdet.data.formats import WILDTRACK, load_index, resolve_layout
from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.metrics import write_frames
from pvhdet.simulator import synthesize
from pvhdet.tracking import TrackPoint, read_tracks_csv, write_tracks_csv
from tests.helpers import LEARN
from tests.helpers import run_cli as run


def test_tracking_a_detections_file_and_scoring_its_tracks(wildtrack_root, tmp_path):
    """Detections = the real annotated people of 100 Wildtrack frames with 10 cm noise, 10 % of
    them dropped and one false positive a frame, with a gap (frames 250-295 missing from the
    file but listed in frames.txt). The CLI tracks them at Wildtrack's 0.5 s and scores the tracks
    like `evaluate-tracks` scores the written file."""
    index = load_index(wildtrack_root, WILDTRACK)
    frames = index.frames[:100]
    rng = np.random.default_rng(1)
    xys, scores = [], []
    for f in frames:
        xy = index.annotation(f).xy
        keep = (rng.random(len(xy)) > 0.1) & (not 250 <= f < 300)  # a gap: nothing detected there
        xy = np.concatenate([xy[keep] + rng.normal(0, 0.1, (int(keep.sum()), 2)), rng.uniform((-3, -9), (9, 27), (1, 2))])
        xys.append(xy)
        scores.append(np.full(len(xy), 0.9))
    write_detections(tmp_path, frames, xys, scores, WILDTRACK.grid)
    write_frames(tmp_path / "frames.txt", frames)
    run(["track", f"detections={tmp_path / 'detections.csv'}", "data=wildtrack", f"data.root={wildtrack_root}", f"hydra.run.dir={tmp_path / 'run'}"])
    tracked = json.loads((tmp_path / "run" / "track_metrics.json").read_text())
    assert tracked["num_frames"] == 100 and tracked["MOTA"] > 0.7 and tracked["IDF1"] > 0.7, tracked
    points = read_tracks_csv(tmp_path / "run" / "tracks.csv")
    in_gap = sum(250 <= p.frame < 300 for p in points)  # only the false positives were detected there
    assert in_gap <= 5 < len(points) // 20, (in_gap, len(points))
    proc = run(
        [
            "evaluate-tracks",
            f"pred={tmp_path / 'run' / 'tracks.csv'}",
            f"gt={wildtrack_root}",
            f"frames={tmp_path / 'frames.txt'}",
            f"json={tmp_path / 'evaluated.json'}",
        ]
    )
    assert "MOTA" in proc.stdout and "IDF1" in proc.stdout
    evaluated = json.loads((tmp_path / "evaluated.json").read_text())
    assert evaluated == pytest.approx(tracked, rel=1e-4)  # the tracks file rounds positions to 0.1 mm (HOTA grades distance)


def test_tracking_the_folders_of_a_dataset_one_at_a_time(wildtrack_root, tmp_path):
    """data.root = two folders (two copies of 20 Wildtrack frames: the same personIDs in both),
    detections = their annotated people, frame ids 100000 apart (pvhdet.frame_ids). Each folder
    is tracked on its own and its people are its own, so the two folders score exactly as one
    does alone, with twice the people, tracks and ID switches; no track spans the folders."""
    folders = []
    for name in ("scene_a", "scene_b"):
        folder = tmp_path / name
        shutil.copytree(wildtrack_root / "calibrations", folder / "calibrations")
        (folder / "annotations_positions").mkdir()
        for path in sorted((wildtrack_root / "annotations_positions").glob("*.json"))[:20]:
            shutil.copy(path, folder / "annotations_positions")
        folders.append(folder)
    index = load_index(folders[0], WILDTRACK)
    scores = {}
    for name, ids in (("one", [0]), ("two", [0, 1])):
        frames = [k * FOLDER_STRIDE + f for k in ids for f in index.frames]
        xys = [index.annotation(f % FOLDER_STRIDE).xy for f in frames]
        write_detections(tmp_path / name, frames, xys, [np.ones(len(xy)) for xy in xys], WILDTRACK.grid)
        write_frames(tmp_path / name / "frames.txt", frames)
        root = folders[0] if name == "one" else "[" + ",".join(str(f) for f in folders) + "]"
        run(
            [
                "track",
                f"detections={tmp_path / name / 'detections.csv'}",
                "data=wildtrack",
                f"data.root={root}",
                f"hydra.run.dir={tmp_path / name / 'run'}",
            ]
        )
        scores[name] = json.loads((tmp_path / name / "run" / "track_metrics.json").read_text())
    one, two = scores["one"], scores["two"]
    assert two["num_frames"] == 2 * one["num_frames"] == 40
    assert [two[k] for k in ("num_gt_ids", "num_pred_ids", "IDSW")] == [2 * one[k] for k in ("num_gt_ids", "num_pred_ids", "IDSW")]
    assert [two[k] for k in ("IDF1", "MOTA", "HOTA")] == pytest.approx([one[k] for k in ("IDF1", "MOTA", "HOTA")])
    spans = {}
    for p in read_tracks_csv(tmp_path / "two" / "run" / "tracks.csv"):
        spans.setdefault(p.track_id, set()).add(p.frame // FOLDER_STRIDE)
    assert all(len(s) == 1 for s in spans.values()), "a track spans two folders"


def test_tracking_a_file_reads_no_dataset(tmp_path):
    """`pvhdet track detections=...` with only a frame rate (given, or stored beside the file)
    reads no dataset, not even the default data root; without any rate it fails in one line
    naming the file. Two people walk 3 m apart for 6 frames at 2 fps."""
    frames = list(range(6))
    xys = [np.array([[0.5 * f, 0.0], [0.5 * f, 3.0]]) for f in frames]
    write_detections(tmp_path / "given", frames, xys, [np.ones(2)] * 6, WILDTRACK.grid)
    run(
        [
            "track",
            f"detections={tmp_path / 'given' / 'detections.csv'}",
            "frame_rate=2",
            "paths.data_dir=/nonexistent",
            f"hydra.run.dir={tmp_path / 'run1'}",
        ]
    )
    points = read_tracks_csv(tmp_path / "run1" / "tracks.csv")
    assert {p.track_id for p in points} == {1, 2} and len(points) == 12
    assert not (tmp_path / "run1" / "track_metrics.json").exists()  # no dataset named: nothing to score against

    write_detections(tmp_path / "stored", frames, xys, [np.ones(2)] * 6, WILDTRACK.grid, frame_rate=2.0)
    run(["track", f"detections={tmp_path / 'stored' / 'detections.csv'}", "tracker=online", f"hydra.run.dir={tmp_path / 'run2'}"])
    online = read_tracks_csv(tmp_path / "run2" / "tracks.csv")
    assert [(p.frame, p.track_id) for p in online] == [(p.frame, p.track_id) for p in points]  # both trackers: two walkers

    proc = run(["track", f"detections={tmp_path / 'given' / 'detections.csv'}", f"hydra.run.dir={tmp_path / 'run3'}"], check=False)
    assert proc.returncode == 2
    error = [line for line in proc.stderr.splitlines() if "error" in line]
    assert len(error) == 1 and str(tmp_path / "given" / "detections.csv") in error[0] and "frame rate is unknown" in error[0], proc.stderr
    for args, problem in (
        (["data=wildtrack"], "names a dataset but not its folder"),  # a dataset named without its root: said, not ignored
        ([f"detections={tmp_path / 'none.csv'}"], "none.csv: no such detections file"),
    ):
        proc = run(
            ["track", f"detections={tmp_path / 'given' / 'detections.csv'}", "frame_rate=2", *args, f"hydra.run.dir={tmp_path / 'run4'}"], check=False
        )
        assert proc.returncode == 2 and problem in proc.stderr, proc.stderr


def test_evaluate_tracks_against_a_true_tracks_file(tmp_path):
    """gt= a tracks.csv: its ids are the identities, no dataset. A copy of the truth scores
    IDF1 1; the same tracks with the ids of two people swapped halfway score less."""
    truth = [TrackPoint(f, i, 0.5 * f, 3.0 * i, 1.0) for f in range(10) for i in (1, 2)]
    swapped = [TrackPoint(p.frame, 3 - p.track_id if p.frame >= 5 else p.track_id, p.x_m, p.y_m, 1.0) for p in truth]
    write_tracks_csv(tmp_path / "truth.csv", truth)
    write_tracks_csv(tmp_path / "swapped.csv", swapped)
    run(["evaluate-tracks", f"pred={tmp_path / 'truth.csv'}", f"gt={tmp_path / 'truth.csv'}", f"json={tmp_path / 'same.json'}"])
    run(["evaluate-tracks", f"pred={tmp_path / 'swapped.csv'}", f"gt={tmp_path / 'truth.csv'}", f"json={tmp_path / 'swap.json'}"])
    same, swap = (json.loads((tmp_path / n).read_text()) for n in ("same.json", "swap.json"))
    assert same["IDF1"] == 1.0 and same["MOTA"] == 1.0 and same["IDSW"] == 0
    assert swap["IDSW"] == 2 and swap["IDF1"] == 0.5 and swap["MOTA"] == pytest.approx(0.9)


def test_tracking_a_checkpoint_on_a_sequence(learned, data_dir, tmp_path):
    """ckpt_path + data: prediction on every frame, then tracking, then MOT metrics."""
    ckpt = learned / "trained" / "checkpoints" / "last.ckpt"
    args = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/learn_ring", *LEARN[:3], "data.synth.frames=40"]
    run(["track", *args, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path}"])
    metrics = json.loads((tmp_path / "track_metrics.json").read_text())
    assert metrics["num_frames"] == 40 and metrics["num_gt_ids"] >= 5
    assert metrics["MOTA"] > 0.2 and metrics["num_pred_ids"] >= 1  # a trained detector gives tracks that mean something
    records = json.loads((tmp_path / "tracks.json").read_text())
    assert [r["frame"] for r in records] == list(range(40))


def test_names_a_dataset():
    assert names_a_dataset(["data=wildtrack", "data.root=/d"]) and names_a_dataset(["++data.root=/d"])
    assert not names_a_dataset(["frame_rate=2", "paths.data_dir=/x", "detections=/d.csv"])
    assert not names_a_dataset(["data.root=null"])


def test_synthetic_walkers_keep_their_identities(tmp_path):
    """The simulator's people are identities over time: the same personIDs in every frame of the
    ring rig, each moving at walking pace (under 1 m per 0.5 s frame) and the layout's clock says 0.5 s."""
    root = synthesize("ring", tmp_path / "ring", frames=8, image_scale=0.1, ring_cameras=3, workers=1, progress=False)
    index = load_index(root, resolve_layout(root, "generic"))
    assert index.layout.frame_rate == 2.0 and index.layout.time_of(3) == 1.5
    anns = [index.annotation(f) for f in index.frames]
    assert all(np.array_equal(np.sort(a.person_id), np.sort(anns[0].person_id)) for a in anns)
    for a, b in pairwise(anns):
        pos_a = dict(zip(a.person_id.tolist(), a.xy))
        steps = [np.linalg.norm(xy - pos_a[pid]) for pid, xy in zip(b.person_id.tolist(), b.xy)]
        assert max(steps) < 1.0
    assert WILDTRACK.time_of(1800) - WILDTRACK.time_of(1795) == pytest.approx(0.5)  # Wildtrack: annotated every 5th of 10 fps
