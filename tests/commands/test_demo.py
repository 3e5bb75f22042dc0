"""`pvhdet demo` end to end at a tiny size: both models trained side by side in their own `pvhdet
fit` processes with the demo's configuration, tested, tracked, the table and the figures written."""

from __future__ import annotations

import json
import math

import lightning as L
import pytest
import torch
from omegaconf import OmegaConf

from pvhdet.commands.demo import thread_share
from pvhdet.hardware import cpu_cores
from pvhdet.lit.callbacks import SharedThreads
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
    # each fit process built the narrow trunks and BEV of experiment=cpu_demo; the PVH model's Z compressor
    # reads twice the baseline's channels (Mult & Concat: the features and the hull-weighted features)
    compressed = {}
    for name in ("baseline", "pvh"):
        state = torch.load(out / name / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)["state_dict"]
        assert state["net.encoder.layer1.0.conv1.weight"].shape[0] == 32, name
        assert state["net.decoder.layer1.0.conv1.weight"].shape[0] == 32, name
        assert state["net.z_compressor.conv.0.weight"].shape[0] == 32, name  # cpu_demo's 32 BEV channels
        compressed[name] = state["net.z_compressor.conv.0.weight"].shape[1]
    assert compressed["pvh"] == 2 * compressed["baseline"]
    # both fit processes followed the shared thread file; when the first ended, the other got its cores
    for name in ("baseline", "pvh"):
        followed = OmegaConf.load(out / name / ".hydra" / "config.yaml").callbacks.threads
        assert followed.path == str(out / "threads.txt"), name
    assert int((out / "threads.txt").read_text()) == thread_share(cpu_cores(), 1)
    figures = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert "test_trajectories.png" in figures and len(figures) >= 4, figures


@pytest.mark.parametrize(("cores", "runs", "share"), [(2, 2, 1), (2, 1, 2), (8, 3, 2), (1, 2, 1), (16, 2, 8)])
def test_thread_share_divides_the_cores_evenly_and_gives_every_run_one(cores, runs, share):
    assert thread_share(cores, runs) == share


class _Recorder(L.LightningModule):
    """Six training steps of a linear layer; records torch's thread count at each step, and at
    step 2 writes ``threads`` into the file (what the demo does when another run ends)."""

    def __init__(self, path, threads):
        super().__init__()
        self.layer, self.path, self.threads, self.seen = torch.nn.Linear(4, 1), path, threads, []

    def training_step(self, batch, batch_idx):
        self.seen.append(torch.get_num_threads())
        if batch_idx == 2:
            self.path.write_text(str(self.threads))
        return self.layer(batch).square().mean()

    def train_dataloader(self):
        return torch.utils.data.DataLoader(torch.randn(6, 4), batch_size=1)

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.1)


def test_shared_threads_sets_the_count_the_file_holds_before_each_batch(tmp_path):
    before = torch.get_num_threads()
    path = tmp_path / "threads.txt"
    path.write_text("1")
    module = _Recorder(path, threads=2)
    trainer = L.Trainer(max_epochs=1, accelerator="cpu", callbacks=[SharedThreads(path)], logger=False,
                        enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False)  # fmt: skip
    try:
        trainer.fit(module)
        assert module.seen == [1, 1, 1, 2, 2, 2]
        path.write_text("not a number")  # unreadable: the count stays
        SharedThreads(path).follow()
        SharedThreads(tmp_path / "missing.txt").follow()
        assert torch.get_num_threads() == 2
    finally:
        torch.set_num_threads(before)
