"""Distributed training on 2 CPU processes (gloo) through every launch path a user takes:
Lightning's own subprocess launcher (`trainer.strategy=ddp`, what `trainer=ddp` does on GPUs),
torchrun (`torchrun -m pvhdet ...`) and SLURM (`srun pvhdet ...`, its environment given to two
processes the way srun starts them). The test metric of the trained checkpoint equals a
single-process test of it, even though the 3 test frames do not divide over 2 processes (the
sampler pads with repeats), and with torchrun and SLURM the second process waits for the first
to render the synthetic data instead of writing it too."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tests.helpers import REPO
from tests.helpers import run_cli as run


def common(data_dir, name: str) -> list[str]:
    # 30 frames -> 27 train+val, 3 test frames: not divisible by 2 processes
    return [
        "experiment=smoke",
        f"paths.data_dir={data_dir}",
        f"data.root={data_dir}/{name}",
        "data.synth.frames=30",
        "callbacks.figures=null",
        "trainer.max_epochs=1",  # one epoch trains, validates and checkpoints: all the test compares
        "trainer.strategy=ddp",
        "trainer.accelerator=cpu",
        "trainer.devices=2",
    ]


def launch(launcher: str, args: list[str], port: int) -> None:
    """Run ``pvhdet <args>`` on 2 processes the way ``launcher`` starts them."""
    env = {**os.environ, "MASTER_ADDR": "127.0.0.1", "MASTER_PORT": str(port)}
    if launcher == "lightning":
        run(args, fresh=True)  # the launcher re-executes this interpreter's argv
        return
    if launcher == "torchrun":
        cmds = [[sys.executable, "-m", "torch.distributed.run", "--nproc_per_node=2", f"--master_port={port}", "-m", "pvhdet", *args]]
        envs = [env]
    else:  # srun: every task is started by SLURM with its rank in the environment
        cmds = [[sys.executable, "-m", "pvhdet", *args]] * 2
        slurm = dict(
            SLURM_NTASKS="2",
            SLURM_NTASKS_PER_NODE="2",
            SLURM_NODEID="0",
            SLURM_JOB_NAME="pvhdet-test",
            SLURM_JOB_ID=str(port),
            SLURM_NODELIST="127.0.0.1",
        )
        envs = [{**env, **slurm, "SLURM_PROCID": str(r), "SLURM_LOCALID": str(r)} for r in range(2)]
    procs = [subprocess.Popen(c, cwd=REPO, env=e, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) for c, e in zip(cmds, envs)]
    outputs = [p.communicate(timeout=900)[0] for p in procs]
    for p, out in zip(procs, outputs):
        assert p.returncode == 0, f"{launcher}: exit {p.returncode}\n{out[-4000:]}"


# Lightning's own launcher (what `trainer=ddp` runs) is in the default suite; torchrun and srun
# (the same training, started by another launcher: about a minute each on 2 cores) run in `make test-all`.
@pytest.mark.parametrize(
    "launcher,port",
    [("lightning", 29611), pytest.param("torchrun", 29612, marks=pytest.mark.slow), pytest.param("srun", 29613, marks=pytest.mark.slow)],
)
def test_ddp_test_metric_equals_single_process(launcher, port, data_dir, tmp_path):
    args = common(data_dir, f"ddp_{launcher}")
    launch(launcher, ["fit", *args, f"hydra.run.dir={tmp_path / 'ddp'}"], port)
    ddp = json.loads((tmp_path / "ddp" / "metrics.json").read_text())
    assert ddp["frames"] == 3
    assert (data_dir / f"ddp_{launcher}" / "synth.done").is_file()
    ckpt = next((tmp_path / "ddp" / "checkpoints").glob("epoch*.ckpt"))
    single = [a for a in args if not a.startswith(("trainer.strategy", "trainer.devices"))]
    run(["test", *single, f"ckpt_path={ckpt}", f"hydra.run.dir={tmp_path / 'single'}"])
    assert json.loads((tmp_path / "single" / "metrics.json").read_text()) == ddp
    assert (tmp_path / "single" / "gt.txt").read_text() == (tmp_path / "ddp" / "gt.txt").read_text()
