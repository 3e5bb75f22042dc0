"""`pvhdet fit` end to end through the CLI: a smoke fit writes its results, a short real training run learns, and a fit across rendered rigs tests on a held-out one."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pvhdet import hardware
from pvhdet.metrics import read_frames
from tests.helpers import run_cli as run


def test_smoke_fit_writes_results(smoke_run):
    metrics = json.loads((smoke_run / "metrics.json").read_text())
    assert set(metrics) >= {"moda", "modp", "precision", "recall"} and metrics["frames"] == 1
    # what the test ran in, and why: the smoke experiment's trainer says 32-true explicitly
    assert metrics["run"]["precision"] == "32-true" and "trainer.precision=32-true" in metrics["run"]["precision_reason"]
    assert hardware.cpu_model() in metrics["run"]["machine"] and hardware.cpu_capability() in metrics["run"]["machine"]
    assert (smoke_run / "checkpoints" / "last.ckpt").is_file()
    assert list((smoke_run / "figures").glob("*.png"))
    frames = {int(line.split()[0]) for line in (smoke_run / "gt.txt").read_text().splitlines()}
    assert frames == {9}  # the last 10 % of the 10 smoke frames (0..9)


def test_training_learns(learned):
    """The trained model beats the untrained one (MODA 0, recall 0: it finds no one) by far. The
    test split is 4 frames, 40 people, so the scores move with the kernels' rounding: measured
    MODA 47.5, recall 60 % with AVX512 kernels and MODA 35, recall 50 % with AVX2 kernels (one
    thread each, Intel Xeon @ 2.00GHz); the bounds are about half of that, far from what a run
    that does not learn gets."""
    untrained = json.loads((learned / "untrained" / "metrics.json").read_text())
    trained = json.loads((learned / "trained" / "metrics.json").read_text())
    assert trained["moda"] > untrained["moda"] + 20, (untrained, trained)
    assert trained["recall"] > untrained["recall"] + 30, (untrained, trained)


@pytest.mark.slow
def test_a_fit_across_two_rendered_rigs_tests_on_the_held_out_one(tmp_path):
    """Two tiny random rigs under one data.root (synth.count=2, rendered by the fit): it trains on
    rig 0 (3 steps; its last frame validates) and tests on rig 1, whose frames every result file
    names by their ids 100000 + frame."""
    out = tmp_path / "run"
    rigs = ["data.synth.rig=random", "+data.synth.count=2", "data.synth.frames=4", "data.split=folders"]
    run(
        [
            "fit",
            "experiment=smoke",
            f"paths.data_dir={tmp_path}",
            f"data.root={tmp_path / 'rigs'}",
            *rigs,
            "callbacks.figures=null",
            f"hydra.run.dir={out}",
        ]
    )
    assert all((tmp_path / "rigs" / f"rig_00{k}" / "synth.done").is_file() for k in (0, 1))
    held_out = [100000, 100001, 100002, 100003]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["frames"] == 4 and metrics["n_gt"] == 40  # 10 walkers in each frame of rig 1
    assert read_frames(out / "frames.txt") == held_out
    assert np.loadtxt(out / "per_frame.csv", delimiter=",", skiprows=1)[:, 0].tolist() == held_out
    assert {int(line.split()[0]) for line in (out / "gt.txt").read_text().splitlines()} == set(held_out)
    logged = np.genfromtxt(next((out / "csv").rglob("metrics.csv")), delimiter=",", names=True)
    assert np.isfinite(logged["trainloss_step"]).sum() == 3
