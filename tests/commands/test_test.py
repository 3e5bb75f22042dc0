"""`pvhdet test`: a reloaded checkpoint reproduces its metrics, another BEV grid is refused, a whole other
dataset (`data.split=all`) is scored like `pvhdet evaluate` scores the files it writes, and several
checkpoints test as one detector (`ensemble=`)."""

from __future__ import annotations

import csv
import json
import shutil

import pytest

from tests.helpers import LEARN, SCORES
from tests.helpers import run_cli as run


def test_reloaded_checkpoint_gives_the_same_metrics(smoke_run, data_dir, tmp_path):
    best = next((smoke_run / "checkpoints").glob("epoch*.ckpt"))
    run(["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={best}", f"hydra.run.dir={tmp_path}"])
    before = json.loads((smoke_run / "metrics.json").read_text())
    after = json.loads((tmp_path / "metrics.json").read_text())
    assert after == before
    assert (tmp_path / "test.txt").read_text() == (smoke_run / "test.txt").read_text()


def test_frame_statistics_are_a_test_option_recorded_in_the_metrics(smoke_run, data_dir, tmp_path):
    """`pvhdet test norm_stats=frame` tests the same frames with the encoder's BatchNorms on each
    frame's own statistics, and metrics.json says which statistics it ran with."""
    best = next((smoke_run / "checkpoints").glob("epoch*.ckpt"))
    run(["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={best}", "norm_stats=frame", f"hydra.run.dir={tmp_path}"])
    before = json.loads((smoke_run / "metrics.json").read_text())
    after = json.loads((tmp_path / "metrics.json").read_text())
    assert before["run"]["norm_stats"] == "running" and after["run"]["norm_stats"] == "frame"
    assert after["frames"] == before["frames"] and after["n_gt"] == before["n_gt"]


def test_checkpoint_on_another_bev_grid_is_refused(smoke_run, data_dir, tmp_path):
    best = next((smoke_run / "checkpoints").glob("epoch*.ckpt"))
    proc = run(
        ["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={best}", "grid.cell=0.2", f"hydra.run.dir={tmp_path}"], check=False
    )
    assert proc.returncode == 2 and "differs from the checkpoint's" in proc.stderr, proc.stderr[-2000:]


def test_a_whole_other_dataset_is_scored_and_equals_evaluate_on_its_files(learned, data_dir, tmp_path):
    """`pvhdet test data.split=all` scores every frame of another dataset (the ring rig rendered
    with another seed), and `pvhdet evaluate` on the files it writes gives the same numbers."""
    ckpt = next((learned / "trained" / "checkpoints").glob("epoch*.ckpt"))
    other = [
        "experiment=smoke",
        f"paths.data_dir={data_dir}",
        f"data.root={data_dir}/other_ring",
        "data.synth.frames=12",
        "data.synth.seed=1",
        "data.split=all",
        *LEARN[:3],
    ]
    run(["test", *other, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'test'}"])
    tested = json.loads((tmp_path / "test" / "metrics.json").read_text())
    assert tested["frames"] == 12 and tested["tp"] > 0
    files = [f"{name}={tmp_path / 'test' / f'{stem}.txt'}" for name, stem in (("pred", "test"), ("gt", "gt"), ("frames", "frames"))]
    run(["evaluate", *files, f"json={tmp_path / 'evaluated.json'}"])
    evaluated = json.loads((tmp_path / "evaluated.json").read_text())
    assert {k: evaluated[k] for k in SCORES} == pytest.approx({k: tested[k] for k in SCORES}, abs=1e-3)


def test_a_condition_test_of_a_sweep_job_is_collected_as_one_more_axis(smoke_run, data_dir, tmp_path):
    """`pvhdet test condition={domain:...}` on a sweep job's checkpoint writes that job's record
    plus the condition (job.json), and `pvhdet collect` reads the folder as a job on that axis; a
    checkpoint outside a job folder, or a condition that is already an axis, is refused before testing."""
    sweep = tmp_path / "sweep"
    job = sweep / "experiment=smoke,seed=0"
    (job / "checkpoints").mkdir(parents=True)
    shutil.copy(next((smoke_run / "checkpoints").glob("epoch*.ckpt")), job / "checkpoints" / "last.ckpt")
    for name in ("metrics.json", "per_frame.csv"):  # the job's own test: the same checkpoint, the same data
        shutil.copy(smoke_run / name, job / name)
    trained = {"overrides": ["experiment=smoke", "seed=0"], "choices": {"experiment": "smoke", "occupancy": "pvh"}, "config": {"seed": 0}}
    (job / "job.json").write_text(json.dumps(trained))
    common = ["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path='{job / 'checkpoints' / 'last.ckpt'}'"]
    tested = sweep / "domain=same_frames,experiment=smoke,seed=0"
    run([*common, "condition={domain:same_frames}", f"hydra.run.dir='{tested}'"])
    record = json.loads((tested / "job.json").read_text())
    assert record["overrides"] == ["domain=same_frames", "experiment=smoke", "seed=0"]
    assert record["choices"] == trained["choices"] and record["config"] == trained["config"]
    assert record["tested"]["checkpoint"] == "experiment=smoke,seed=0/checkpoints/last.ckpt"
    assert "condition={domain:same_frames}" in record["tested"]["overrides"]
    assert json.loads((tested / "metrics.json").read_text())["moda"] == json.loads((job / "metrics.json").read_text())["moda"]

    run(["collect", str(sweep)])
    rows = {r["label"]: r for r in json.loads((sweep / "results.json").read_text())["rows"]}
    assert rows["domain=same_frames"]["seeds"] == ["0"]
    assert rows["domain=same_frames"]["moda"] == pytest.approx(json.loads((tested / "metrics.json").read_text())["moda"])

    loose = tmp_path / "loose.ckpt"
    shutil.copy(job / "checkpoints" / "last.ckpt", loose)
    proc = run([*common[:3], f"ckpt_path={loose}", "condition={domain:x}", f"hydra.run.dir={tmp_path / 'a'}"], check=False)
    assert proc.returncode == 2 and "a condition test needs a checkpoint of a finished" in proc.stderr, proc.stderr[-2000:]
    proc = run([*common, "condition={seed:3}", f"hydra.run.dir={tmp_path / 'b'}"], check=False)
    assert proc.returncode == 2 and "seed is already an axis of the trained job" in proc.stderr, proc.stderr[-2000:]
    assert not (tmp_path / "a" / "metrics.json").exists() and not (tmp_path / "b" / "metrics.json").exists()


def test_decode_overrides_the_checkpoints_decoding_and_is_recorded(learned, data_dir, tmp_path):
    """`pvhdet test decode={threshold: 0.2}` keeps the heatmap peaks down to 0.2 where the checkpoint
    keeps those of 0.4 and up: the same peaks above 0.4 (non-maximum suppression does not depend on
    the threshold) and more below; metrics.json records the decoding used. An unknown key is refused."""
    ckpt = next((learned / "trained" / "checkpoints").glob("epoch*.ckpt"))
    common = ["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/learn_ring", *LEARN, f"ckpt_path={ckpt}"]
    run([*common, f"hydra.run.dir={tmp_path / 'own'}"])
    run([*common, "decode={threshold: 0.2}", f"hydra.run.dir={tmp_path / 'low'}"])
    rows = {d: list(csv.DictReader((tmp_path / d / "detections.csv").read_text().splitlines())) for d in ("own", "low")}
    key = lambda r: (r["frame"], r["x_m"], r["y_m"], r["score"])
    assert min(float(r["score"]) for r in rows["own"]) >= 0.4
    assert sorted(key(r) for r in rows["low"] if float(r["score"]) >= 0.4) == sorted(key(r) for r in rows["own"])
    assert any(float(r["score"]) < 0.4 for r in rows["low"]) and min(float(r["score"]) for r in rows["low"]) >= 0.2
    own, low = (json.loads((tmp_path / d / "metrics.json").read_text())["run"]["decode"] for d in ("own", "low"))
    assert own["threshold"] == 0.4 and low == {**own, "threshold": 0.2}
    proc = run([*common, "decode={radius: 2}", f"hydra.run.dir={tmp_path / 'bad'}"], check=False)
    assert proc.returncode == 2 and "decode must be a mapping with keys among" in proc.stderr


def test_an_ensemble_of_one_checkpoint_twice_tests_as_that_checkpoint(learned, data_dir, tmp_path):
    """`pvhdet test ensemble=[<ckpt>]` with that same checkpoint as `ckpt_path` averages two equal
    models: the same scores and detections as the checkpoint alone, and metrics.json lists both
    members; with a one-step model as the second member the heatmap is the mean of the two (other
    detections). A missing member, one on another BEV grid or one that needs other inputs is
    refused before testing; `fit` refuses an ensemble."""
    trained = next((learned / "trained" / "checkpoints").glob("epoch*.ckpt"))
    fit = ["fit", "experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/learn_ring", *LEARN[2:]]
    one_step = [*fit, "trainer.max_epochs=1", "+trainer.limit_train_batches=1", "test_after_fit=false"]  # members: seconds each
    for name, kind in (("early", LEARN[:2]), ("fine", [*LEARN[:2], "grid.cell=0.2"]), ("baseline", ["occupancy=none", "fusion=none"])):
        run([*one_step, *kind, f"hydra.run.dir={tmp_path / name}"])
    member = {name: next((tmp_path / name / "checkpoints").glob("*.ckpt")) for name in ("early", "fine", "baseline")}

    common = ["test", *fit[1:], *LEARN[:2], f"ckpt_path={trained}"]
    run([*common, f"hydra.run.dir={tmp_path / 'alone'}"])
    run([*common, f"ensemble=[{trained}]", f"hydra.run.dir={tmp_path / 'twice'}"])
    run([*common, f"ensemble=[{member['early']}]", f"hydra.run.dir={tmp_path / 'mixed'}"])
    alone, twice, mixed = (json.loads((tmp_path / d / "metrics.json").read_text()) for d in ("alone", "twice", "mixed"))
    assert {k: twice[k] for k in SCORES} == pytest.approx({k: alone[k] for k in SCORES}, abs=1e-4)
    assert twice["checkpoint"] == [str(trained), str(trained)] and alone["checkpoint"] == trained.name
    assert mixed["checkpoint"] == [str(trained), str(member["early"])]
    rows = {
        d: sorted(csv.DictReader((tmp_path / d / "detections.csv").read_text().splitlines()), key=lambda r: (r["frame"], r["x_m"], r["y_m"]))
        for d in ("alone", "twice", "mixed")
    }
    cells = lambda d: [(r["frame"], r["x_m"], r["y_m"]) for r in rows[d]]
    assert cells("twice") == cells("alone") and cells("mixed") != cells("alone")
    assert [float(r["score"]) for r in rows["twice"]] == pytest.approx([float(r["score"]) for r in rows["alone"]], abs=1e-4)

    refusals = {
        "missing": (tmp_path / "none.ckpt", "ensemble: checkpoint not found"),
        "fine_test": (member["fine"], "its BEV grid or input size differs"),
        "baseline_test": (member["baseline"], "members differ in needs_silhouettes"),
    }
    for name, (file, why) in refusals.items():
        proc = run([*common, f"ensemble=[{file}]", f"hydra.run.dir={tmp_path / name}"], check=False)
        assert proc.returncode == 2 and why in proc.stderr, proc.stderr[-2000:]
        assert not (tmp_path / name / "metrics.json").exists()
    proc = run([*fit, f"ensemble=[{trained}]", f"hydra.run.dir={tmp_path / 'fit'}"], check=False)
    assert proc.returncode == 2 and "fit trains one model" in proc.stderr, proc.stderr[-2000:]
