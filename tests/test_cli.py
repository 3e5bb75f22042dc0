"""The `pvhdet` command line: help, evaluate, data-check, and errors as one line with exit 2."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys

import pytest

from tests.helpers import REPO
from tests.helpers import run_cli as run


def test_help_lists_subcommands():
    out = run(["--help"]).stdout
    for cmd in ("fit", "validate", "test", "predict", "evaluate", "synth", "data-check", "silhouettes", "demo", "bench"):
        assert f"  {cmd} " in out


def test_unknown_subcommand_exits_2():
    proc = run(["fitt"], check=False)
    assert proc.returncode == 2 and "unknown subcommand" in proc.stderr


def test_evaluate_scores_reference_files(tmp_path):
    # frame 0: two people, one found at 0.25 m (10 grid units), one missed; one far false positive.
    # frame 5: one person found exactly. TP=2, FP=1, FN=1, N=3 -> MODA = 1 - 2/3 = 33.3 %,
    # MODP = ((1 - 0.25/0.5) + 1) / 2 = 75 %, precision 2/3, recall 2/3.
    (tmp_path / "gt.txt").write_text("0 100 100\n0 300 300\n5 50 60\n")
    (tmp_path / "pred.txt").write_text("0 110 100\n0 900 900\n5 50 60\n")
    run(["evaluate", f"pred={tmp_path / 'pred.txt'}", f"gt={tmp_path / 'gt.txt'}", f"json={tmp_path / 'm.json'}"])
    scores = json.loads((tmp_path / "m.json").read_text())
    assert scores["moda"] == pytest.approx(100 / 3, abs=1e-3)
    assert scores["modp"] == pytest.approx(75.0, abs=1e-3)
    assert scores["precision"] == pytest.approx(200 / 3, abs=1e-3)
    assert scores["recall"] == pytest.approx(200 / 3, abs=1e-3)


def test_data_check_on_real_wildtrack(wildtrack_root):
    out = run(["data-check", "data=wildtrack", f"data.root={wildtrack_root}"]).stdout
    rows = [line.split() for line in out.splitlines() if line.startswith(("CVLab", "IDIAP"))]
    assert len(rows) == 7
    assert all(float(r[2]) < 20 for r in rows)  # median px


def test_data_check_broken_dataset_prints_one_line(tmp_path, wildtrack_root):
    root = tmp_path / "w"
    shutil.copytree(wildtrack_root / "calibrations", root / "calibrations")
    (root / "annotations_positions").mkdir()
    (root / "annotations_positions" / "00000000.json").write_text('[{"personID": 1}')
    for p in root.rglob("*"):
        p.chmod(0o755 if p.is_dir() else 0o644)
    proc = run(["data-check", "data=wildtrack", f"data.root={root}"], check=False)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "00000000.json" in lines[0] and "Traceback" not in proc.stderr


def test_a_failing_multirun_job_is_reported_and_the_others_run(tmp_path, wildtrack_root):
    """Job 0 points at a dataset without its camera folders, job 1 at the real one: Hydra runs
    both, the run exits non-zero, and the failure names the missing folder."""
    (tmp_path / "empty").mkdir()
    proc = run(
        ["data-check", "-m", "data=wildtrack", f"data.root={tmp_path / 'empty'},{wildtrack_root}", f"hydra.sweep.dir={tmp_path / 'sweep'}"],
        check=False,
    )
    assert proc.returncode != 0
    assert str(tmp_path / "empty") in proc.stderr
    rows = [line.split() for line in proc.stdout.splitlines() if line.startswith(("CVLab", "IDIAP"))]
    assert len(rows) == 7  # the second job ran to the end after the first had failed


@pytest.mark.parametrize("content", [b"", b"not a zip at all", b"PK\x03\x04" + bytes(range(256)) * 4])
def test_corrupt_checkpoint_prints_one_line(tmp_path, content):
    ckpt = tmp_path / "broken.ckpt"
    ckpt.write_bytes(content)
    proc = run(["test", "experiment=smoke", f"ckpt_path={ckpt}", f"paths.data_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'run'}"], check=False)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert proc.returncode == 2, proc.stderr[-2000:]
    assert len(lines) == 1 and "broken.ckpt" in lines[0] and "Traceback" not in proc.stderr


def test_hydra_flags_work_in_any_position():
    """`--cfg job` and `--help` after overrides, and overrides on both sides of a flag."""
    for args in (["experiment=smoke", "--cfg", "job", "trainer.max_epochs=7"], ["--cfg", "job", "experiment=smoke", "trainer.max_epochs=7"]):
        out = run(["fit", *args]).stdout
        assert "max_epochs: 7" in out and "task_name: fit" in out and "num_views: 3" in out
    assert "== Configuration groups ==" in run(["fit", "experiment=smoke", "--help"]).stdout
    assert "task_name: test" in run(["test", "experiment=smoke", "--cfg", "job"]).stdout


def test_hydra_argv_puts_flags_before_overrides():
    from pvhdet.cli import hydra_argv

    assert hydra_argv(["a=1", "--cfg", "job", "b=2"], None) == ["--cfg", "job", "a=1", "b=2"]
    assert hydra_argv(["-m", "a=1,2", "~b"], None) == ["-m", "a=1,2", "~b"]
    assert hydra_argv(["a=1"], REPO) == ["--config-dir", str(REPO), "a=1"]


def test_python_dash_m_runs_the_cli():
    proc = subprocess.run([sys.executable, "-m", "pvhdet", "--help"], capture_output=True, text=True, cwd=REPO)
    assert proc.returncode == 0 and "  fit " in proc.stdout


def test_a_project_conf_adds_experiments(tmp_path):
    """A researcher's ./conf/experiment/my_run.yaml is an option of `experiment`; a project file
    named like a packaged one would be ignored by Hydra, so it is reported."""
    (tmp_path / "conf" / "experiment").mkdir(parents=True)
    (tmp_path / "conf" / "experiment" / "my_run.yaml").write_text("# @package _global_\ndefaults:\n  - smoke\ntrainer:\n  max_epochs: 7\n")
    cmd = [sys.executable, "-m", "pvhdet", "fit", "experiment=my_run", "--cfg", "job"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "max_epochs: 7" in proc.stdout and "num_views: 3" in proc.stdout
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=elsewhere, env={**os.environ, "PVHDET_CONF": str(tmp_path / "conf")})
    assert proc.returncode == 0 and "max_epochs: 7" in proc.stdout
    (tmp_path / "conf" / "experiment" / "smoke.yaml").write_text("# @package _global_\n")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "pvhdet",
            "fit",
            "experiment=my_run",
            "trainer.max_epochs=0",
            f"paths.data_dir={tmp_path}/data",
            f"hydra.run.dir={tmp_path}/run",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert "experiment/smoke.yaml have the names of packaged configs" in proc.stdout + proc.stderr


def test_a_bad_data_option_raised_while_hydra_builds_the_datamodule_prints_one_line(tmp_path):
    """A held-out-folder split of one folder is refused by the DataModule's constructor: one line naming the option, exit 2."""
    proc = run(["fit", "experiment=smoke", "data.split=folders", f"paths.data_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'run'}"], check=False)
    errors = [line for line in proc.stderr.splitlines() if "error" in line.lower()]
    assert proc.returncode == 2 and len(errors) == 1 and "data.split=folders holds out whole folders" in errors[0], proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr and "InstantiationException" not in proc.stderr
