"""`pvhdet demo` end to end at a tiny size: both models trained side by side in their own `pvhdet
fit` processes with the demo's configuration, tested, tracked, the table and the figures written."""

from __future__ import annotations

import json
import math

import torch

from tests.helpers import run_cli as run

TINY = ["data.synth.frames=40", "data.input_size=[64,96]", "data.num_workers=0", "trainer.max_epochs=1"]


def test_demo_trains_both_models_with_its_configuration_and_writes_table_and_figures(tmp_path):
    out = tmp_path / "demo"
    overrides = ",".join(f"'{o}'" for o in [f"data.root={tmp_path}/wildtrack", *TINY])
    run(["demo", "profile=quick", f"paths.data_dir={tmp_path}", f"profile.overrides=[{overrides}]", f"hydra.run.dir={out}"], timeout=600)
    summary = json.loads((out / "results.json").read_text())
    assert summary["profile"] == "quick" and set(summary["results"]) == {"baseline", "pvh"}
    table = (out / "results.md").read_text()
    for name, row in summary["results"].items():
        assert all(math.isfinite(row[key]) for key in ("moda", "modp", "precision", "recall", "mota", "idf1", "train_s")), name
        assert row["run"]["precision"] in table
    assert "Baseline (3D feature pulling)" in table and "+PVH (Mult & Concat, ours)" in table
    # each fit process built the narrow trunks of experiment=cpu_demo; the PVH model's Z compressor
    # reads twice the baseline's channels (Mult & Concat: the features and the hull-weighted features)
    compressed = {}
    for name in ("baseline", "pvh"):
        state = torch.load(out / name / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)["state_dict"]
        assert state["net.encoder.layer1.0.conv1.weight"].shape[0] == 32, name
        assert state["net.decoder.layer1.0.conv1.weight"].shape[0] == 32, name
        compressed[name] = state["net.z_compressor.conv.0.weight"].shape[1]
    assert compressed["pvh"] == 2 * compressed["baseline"]
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert "test_trajectories.png" in figures and len(figures) >= 4, figures
