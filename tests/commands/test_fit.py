"""`pvhdet fit` end to end through the CLI: a smoke fit writes its results, and a short real training run learns."""

from __future__ import annotations

import json

from pvhdet import hardware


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
    """The trained model beats the untrained one by far."""
    untrained = json.loads((learned / "untrained" / "metrics.json").read_text())
    trained = json.loads((learned / "trained" / "metrics.json").read_text())
    assert trained["moda"] > untrained["moda"] + 30, (untrained, trained)
    assert trained["recall"] > 50
