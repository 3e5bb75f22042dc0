"""Resumable, deterministic training end to end: two runs with one seed are identical, and a run killed with SIGKILL
mid-epoch then resumed with ``ckpt_path=last`` ends exactly where an uninterrupted run ends (weights bit for bit,
test metrics, detections); a resume with another sampling contract is refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from tests.helpers import REPO
from tests.helpers import run_cli as run

STEPS_PER_EPOCH = 24


def common(data_dir: Path) -> list[str]:
    return [
        "experiment=smoke",
        f"paths.data_dir={data_dir}",
        f"data.root={data_dir}/resume_ring",
        "data.synth.frames=30",
        "callbacks.figures=null",
        "trainer.max_epochs=2",
        "callbacks.step_checkpoint.every_n_train_steps=5",
        "seed=3",
    ]


def weights(run_dir: Path) -> dict[str, torch.Tensor]:
    return torch.load(run_dir / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)["state_dict"]


def assert_same_run(a: Path, b: Path) -> None:
    wa, wb = weights(a), weights(b)
    assert wa.keys() == wb.keys()
    different = [k for k in wa if not torch.equal(wa[k], wb[k])]
    assert not different, f"{len(different)} tensors differ, e.g. {different[:3]}"
    assert json.loads((a / "metrics.json").read_text()) == json.loads((b / "metrics.json").read_text())
    assert (a / "test.txt").read_text() == (b / "test.txt").read_text()


@pytest.fixture(scope="module")
def whole_run(data_dir, tmp_path_factory) -> Path:
    """An uninterrupted run: the reference of both end-to-end tests."""
    out = tmp_path_factory.mktemp("whole")
    run(["fit", *common(data_dir), f"hydra.run.dir={out}"])
    return out


@pytest.mark.slow  # the kill-and-resume test below compares against the same uninterrupted run
def test_two_runs_with_one_seed_are_identical(whole_run, data_dir, tmp_path):
    run(["fit", *common(data_dir), f"hydra.run.dir={tmp_path / 'b'}"])
    assert_same_run(whole_run, tmp_path / "b")
    run(["fit", *common(data_dir), "seed=4", f"hydra.run.dir={tmp_path / 'c'}"])
    wa, wc = weights(whole_run), weights(tmp_path / "c")
    assert any(not torch.equal(wa[k], wc[k]) for k in wa)  # the seed matters, so the equality above means something


def kill_mid_second_epoch(args: list[str], run_dir: Path, timeout: float = 300) -> None:
    """Start ``pvhdet fit`` and SIGKILL it once a step checkpoint of the second epoch is on disk.
    Its output goes to a file beside the run (a pipe nobody reads could fill and stall it)."""
    log = run_dir.parent / f"{run_dir.name}.log"
    ckpts = run_dir / "checkpoints"
    deadline = time.monotonic() + timeout
    with open(log, "wb") as out:
        proc = subprocess.Popen([sys.executable, "-m", "pvhdet.cli", *args], cwd=REPO, stdout=out, stderr=subprocess.STDOUT)
        try:
            while time.monotonic() < deadline:
                epoch_end, step = ckpts / "last.ckpt", ckpts / "last-step.ckpt"
                if epoch_end.is_file() and step.is_file() and step.stat().st_mtime > epoch_end.stat().st_mtime:
                    os.kill(proc.pid, signal.SIGKILL)
                    proc.wait()
                    return
                if proc.poll() is not None:
                    pytest.fail(f"the run ended (rc {proc.returncode}) before it could be killed:\n{log.read_text()[-3000:]}")
                time.sleep(0.02)
            pytest.fail("no step checkpoint in the second epoch before the timeout")
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()


def test_sigkill_mid_epoch_then_resume_equals_an_uninterrupted_run(whole_run, data_dir, tmp_path):
    killed = tmp_path / "killed"
    kill_mid_second_epoch(["fit", *common(data_dir), f"hydra.run.dir={killed}"], killed)
    assert not (killed / "metrics.json").exists()  # it really died before the end
    saved = {p.name: torch.load(p, map_location="cpu", weights_only=False)["global_step"] for p in (killed / "checkpoints").glob("*.ckpt")}
    assert not list((killed / "checkpoints").glob("*.tmp*"))  # every file there is a whole checkpoint (they all loaded)
    step = saved["last-step.ckpt"]
    assert STEPS_PER_EPOCH < step < 2 * STEPS_PER_EPOCH and step % STEPS_PER_EPOCH  # resuming mid-epoch, not at a boundary
    proc = run(["fit", *common(data_dir), "ckpt_path=last", f"hydra.run.dir={killed}"])
    assert_same_run(whole_run, killed)
    assert "not resumable" not in proc.stderr  # Lightning sees the training loader as resumable


def test_resume_with_another_sampling_contract_is_refused(whole_run, data_dir, tmp_path):
    """Resuming with another batch size would silently train on another order: refused, one line."""
    proc = run(
        ["fit", *common(data_dir), f"ckpt_path={whole_run / 'checkpoints' / 'last-step.ckpt'}", "data.batch_size=2", f"hydra.run.dir={tmp_path}"],
        check=False,
    )
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert "cannot resume" in proc.stderr and "batch_size" in proc.stderr
