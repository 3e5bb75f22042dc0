"""`pvhdet predict`: detections per frame, no split needed, reference-format files that score like `pvhdet test`."""

from __future__ import annotations

import json

import pytest

from tests.helpers import LEARN, SCORES
from tests.helpers import run_cli as run


def test_predict_writes_detections(smoke_run, data_dir, tmp_path):
    run(
        [
            "predict",
            "experiment=smoke",
            f"paths.data_dir={data_dir}",
            f"ckpt_path={smoke_run / 'checkpoints' / 'last.ckpt'}",
            f"out={tmp_path}",
            f"hydra.run.dir={tmp_path}",
        ]
    )
    records = json.loads((tmp_path / "detections.json").read_text())
    assert [r["frame"] for r in records] == list(range(10))
    csv_rows = (tmp_path / "detections.csv").read_text().splitlines()
    assert csv_rows[0] == "frame,x_m,y_m,grid_x,grid_y,score"
    assert len(csv_rows) - 1 == sum(len(r["detections"]) for r in records)


def test_predict_needs_no_split_and_writes_reference_files(learned, data_dir, tmp_path):
    """predict runs on a 2-frame dataset (too small to split) and its reference-format files score
    like `pvhdet test` on all of those frames."""
    ckpt = learned / "trained" / "checkpoints" / "last.ckpt"
    two = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/two_ring", "data.synth.frames=2", *LEARN[:3]]
    run(["predict", *two, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'predict'}"])
    assert [r["frame"] for r in json.loads((tmp_path / "predict" / "detections.json").read_text())] == [0, 1]
    run(["test", *two, "data.split=all", f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'test'}"])
    assert (tmp_path / "predict" / "test.txt").read_text() == (tmp_path / "test" / "test.txt").read_text()
    files = [f"{name}={tmp_path / 'predict' / f'{stem}.txt'}" for name, stem in (("pred", "test"), ("gt", "gt"), ("frames", "frames"))]
    run(["evaluate", *files, f"json={tmp_path / 'evaluated.json'}"])
    tested = json.loads((tmp_path / "test" / "metrics.json").read_text())
    evaluated = json.loads((tmp_path / "evaluated.json").read_text())
    assert {k: evaluated[k] for k in SCORES} == pytest.approx({k: tested[k] for k in SCORES}, abs=1e-3)
