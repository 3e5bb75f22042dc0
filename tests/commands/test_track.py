"""`pvhdet track` and `pvhdet evaluate-tracks` end to end: on perturbed real Wildtrack annotations
(a detections file), and on a trained checkpoint over a synthetic sequence whose people keep
their identities."""

from __future__ import annotations

import json
from itertools import pairwise

import numpy as np
import pytest

from pvhdet.data.formats import WILDTRACK, load_index, resolve_layout
from pvhdet.metrics import write_frames
from pvhdet.simulator import synthesize
from pvhdet.tracking import read_tracks_csv
from pvhdet.tracking.files import write_detections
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
    assert evaluated == pytest.approx(tracked, rel=1e-5)  # the tracks file rounds positions to 0.1 mm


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
