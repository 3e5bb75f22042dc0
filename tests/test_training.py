"""End to end through the CLI: smoke fit + test, reload, predict, the ablation multiruns and the
collector, the notebook, and a real learning check."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from helpers import REPO as ROOT
from helpers import run_cli as run


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory, data_dir) -> Path:
    out = tmp_path_factory.mktemp("smoke_run")
    run(["fit", "experiment=smoke", f"paths.data_dir={data_dir}", f"hydra.run.dir={out}", "occupancy=pvh", "fusion=mult_concat"])
    return out


def test_smoke_fit_writes_results(smoke_run):
    metrics = json.loads((smoke_run / "metrics.json").read_text())
    assert set(metrics) >= {"moda", "modp", "precision", "recall"} and metrics["frames"] == 1
    assert (smoke_run / "checkpoints" / "last.ckpt").is_file()
    assert list((smoke_run / "figures").glob("*.png"))
    frames = {int(line.split()[0]) for line in (smoke_run / "gt.txt").read_text().splitlines()}
    assert frames == {9}  # the last 10 % of the 10 smoke frames (0..9)


def test_reloaded_checkpoint_gives_the_same_metrics(smoke_run, data_dir, tmp_path):
    best = next((smoke_run / "checkpoints").glob("epoch*.ckpt"))
    run(["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={best}", f"hydra.run.dir={tmp_path}"])
    before = json.loads((smoke_run / "metrics.json").read_text())
    after = json.loads((tmp_path / "metrics.json").read_text())
    assert after == before
    assert (tmp_path / "test.txt").read_text() == (smoke_run / "test.txt").read_text()


def test_checkpoint_on_another_bev_grid_is_refused(smoke_run, data_dir, tmp_path):
    best = next((smoke_run / "checkpoints").glob("epoch*.ckpt"))
    proc = run(["test", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={best}", "data.bev_cell=0.2",
                f"hydra.run.dir={tmp_path}"], check=False)
    assert proc.returncode == 2 and "differs from the checkpoint's" in proc.stderr, proc.stderr[-2000:]


def test_predict_writes_detections(smoke_run, data_dir, tmp_path):
    run(["predict", "experiment=smoke", f"paths.data_dir={data_dir}", f"ckpt_path={smoke_run / 'checkpoints' / 'last.ckpt'}", f"out={tmp_path}", f"hydra.run.dir={tmp_path}"])
    records = json.loads((tmp_path / "detections.json").read_text())
    assert [r["frame"] for r in records] == list(range(10))
    csv_rows = (tmp_path / "detections.csv").read_text().splitlines()
    assert csv_rows[0] == "frame,x_m,y_m,grid_x,grid_y,score"
    assert len(csv_rows) - 1 == sum(len(r["detections"]) for r in records)


def smoke_overrides(data_dir: Path) -> list[str]:
    """experiment=smoke's settings as overrides, so an ablation experiment runs at smoke size."""
    smoke = OmegaConf.to_container(OmegaConf.load(ROOT / "src/pvhdet/conf/experiment/smoke.yaml"), resolve=False)
    flat = []

    def hydra_value(value) -> str:  # Hydra's override grammar: {k:v,...}, [a,b], null, true
        if isinstance(value, dict):
            return "{" + ",".join(f"{k}:{hydra_value(v)}" for k, v in value.items()) + "}"
        if isinstance(value, list):
            return "[" + ",".join(hydra_value(v) for v in value) + "]"
        return "null" if value is None else str(value).lower() if isinstance(value, bool) else str(value)

    def walk(node: dict, prefix: str) -> None:
        for key, value in node.items():
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")
            else:
                flat.append(f"++{prefix}{key}={hydra_value(value)}")  # ++: set, adding the key if new

    walk({k: v for k, v in smoke.items() if k != "defaults"}, "")
    return ["data=synthetic_ring", *flat, f"paths.data_dir={data_dir}", "test_after_fit=true"]


@pytest.mark.parametrize("experiment,rows", [("ablation_fusion", 5), ("ablation_hull", 2)])
def test_ablation_multirun_and_collector(experiment, rows, data_dir, tmp_path):
    sweep = tmp_path / "sweep"
    run(["fit", "-m", f"experiment={experiment}", *smoke_overrides(data_dir), f"hydra.sweep.dir={sweep}"], timeout=1500)
    assert len(list(sweep.glob("*/metrics.json"))) == rows
    proc = subprocess.run([sys.executable, str(ROOT / "experiments" / "collect.py"), str(sweep)], capture_output=True, text=True, check=True)
    table = [line for line in proc.stdout.splitlines() if line.startswith("| ") and "MODA" not in line]
    assert len(table) == rows
    first = "Baseline" if experiment == "ablation_fusion" else "+VH"
    assert table[0].startswith(f"| {first} |")
    assert (sweep / "ablation.png").is_file() and (sweep / "tables.md").is_file()


def test_notebook_runs_top_to_bottom(smoke_run, data_dir, tmp_path):
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(ROOT / "notebooks" / "inspect_heatmaps.ipynb", as_version=4)
    os.environ.update(PVHDET_CKPT=str(smoke_run / "checkpoints" / "last.ckpt"), PVHDET_DATA_ROOT=str(data_dir / "smoke_ring"), PVHDET_FIG_DIR=str(tmp_path))
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    assert "mean per-frame MODA" in outputs
    assert {p.name for p in tmp_path.glob("*.png")} >= {"views.png", "occupancy.png", "bev.png"}


LEARN = ["occupancy=pvh", "fusion=mult_concat", "callbacks.figures=null", "data.synth.frames=40"]


@pytest.fixture(scope="module")
def learned(data_dir, tmp_path_factory) -> Path:
    """A short real training run (10 epochs on a 40-frame ring rig) and its untrained twin."""
    out = tmp_path_factory.mktemp("learned")
    common = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/learn_ring", *LEARN]
    run(["fit", *common, "trainer.max_epochs=0", f"hydra.run.dir={out / 'untrained'}"])
    run(["fit", *common, "trainer.max_epochs=10", f"hydra.run.dir={out / 'trained'}"])
    return out


def test_training_learns(learned):
    """The trained model beats the untrained one by far."""
    untrained = json.loads((learned / "untrained" / "metrics.json").read_text())
    trained = json.loads((learned / "trained" / "metrics.json").read_text())
    assert trained["moda"] > untrained["moda"] + 30, (untrained, trained)
    assert trained["recall"] > 50


SCORES = ("moda", "modp", "precision", "recall", "tp", "fp", "fn", "n_gt")


def test_a_whole_other_dataset_is_scored_and_equals_evaluate_on_its_files(learned, data_dir, tmp_path):
    """`pvhdet test data.split=all` scores every frame of another dataset (the ring rig rendered
    with another seed), and `pvhdet evaluate` on the files it writes gives the same numbers."""
    ckpt = next((learned / "trained" / "checkpoints").glob("epoch*.ckpt"))
    other = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/other_ring", "data.synth.frames=12",
             "data.synth.seed=1", "data.split=all", *LEARN[:3]]
    run(["test", *other, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'test'}"])
    tested = json.loads((tmp_path / "test" / "metrics.json").read_text())
    assert tested["frames"] == 12 and tested["tp"] > 0
    files = [f"{name}={tmp_path / 'test' / f'{stem}.txt'}" for name, stem in (("pred", "test"), ("gt", "gt"), ("frames", "frames"))]
    run(["evaluate", *files, f"json={tmp_path / 'evaluated.json'}"])
    evaluated = json.loads((tmp_path / "evaluated.json").read_text())
    assert {k: evaluated[k] for k in SCORES} == pytest.approx({k: tested[k] for k in SCORES}, abs=1e-3)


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
