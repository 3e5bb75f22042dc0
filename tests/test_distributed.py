"""Lightning DDP on 2 CPU processes (gloo): the test metric equals the single-process one, even
when the test split's size does not divide the world size (the sampler pads with repeats)."""

from __future__ import annotations

import json

from helpers import run_cli as run


def test_ddp_test_metric_equals_single_process(data_dir, tmp_path):
    common = ["experiment=smoke", f"paths.data_dir={data_dir}", f"data.root={data_dir}/ddp_ring", "data.synth.frames=30",
              "data.train_fraction=0.9", "callbacks.figures=null", "trainer.max_epochs=2", "data.val_fraction=0.1"]
    # 30 frames -> 27 train+val, 3 test frames: not divisible by 2 processes
    run(["fit", *common, "trainer=ddp_cpu", f"hydra.run.dir={tmp_path / 'ddp'}"])
    ddp = json.loads((tmp_path / "ddp" / "metrics.json").read_text())
    assert ddp["frames"] == 3
    ckpt = next((tmp_path / "ddp" / "checkpoints").glob("epoch*.ckpt"))
    run(["test", *common, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'single'}"])
    single = json.loads((tmp_path / "single" / "metrics.json").read_text())
    assert single == ddp
    assert (tmp_path / "single" / "gt.txt").read_text() == (tmp_path / "ddp" / "gt.txt").read_text()
