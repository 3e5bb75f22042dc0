"""A seeded ablation sweep at smoke size: interrupted, resumed, collected into a table; its result
files alone, copied elsewhere, are skipped by a rerun on another machine and collected again."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pvhdet.metrics import mean_std
from tests.helpers import REPO
from tests.helpers import run_cli as run


def sweep_args(data_dir: Path, sweep: Path) -> list[str]:
    """The hull sweep narrowed to two rows, two seeds each, at smoke size: four jobs."""
    return [
        "fit",
        "+sweep=hull",
        "experiment=smoke",
        "occupancy=visual_hull,pvh",
        "seed=0,1",
        f"paths.data_dir={data_dir}",
        f"hydra.sweep.dir={sweep}",
    ]


@pytest.mark.slow  # about 2 minutes on 2 cores: five smoke jobs; collect, skipping and sweep composition have fast tests
def test_sweep_resumes_after_a_kill_and_collects_seed_statistics(data_dir, tmp_path):
    sweep = tmp_path / "sweep"
    proc = subprocess.Popen([sys.executable, "-m", "pvhdet.cli", *sweep_args(data_dir, sweep)], cwd=REPO, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    deadline = time.monotonic() + 600
    while not list(sweep.glob("*/job.json")) and time.monotonic() < deadline and proc.poll() is None:  # a job's last file
        time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)  # mid-sweep: one job finished, the next one started
    proc.wait()
    first = list(sweep.glob("*/metrics.json"))
    assert len(first) == 1, "the sweep should be killed after its first job"
    stamp = first[0].stat().st_mtime_ns

    out = run(sweep_args(data_dir, sweep), timeout=900)
    assert "finished before (job.json, metrics.json, per_frame.csv match its config): skipped" in out.stdout + out.stderr
    assert first[0].stat().st_mtime_ns == stamp  # not rerun
    jobs = sorted(sweep.glob("*/metrics.json"))
    assert len(jobs) == 4
    assert {p.parent.name for p in jobs} == {
        f"experiment=smoke,fusion=mult_concat,occupancy={o},seed={s}" for o in ("pvh", "visual_hull") for s in (0, 1)
    }

    run(["collect", str(sweep)])
    result = json.loads((sweep / "results.json").read_text())
    assert [r["label"] for r in result["rows"]] == ["Mult & Concat PVH", "Mult & Concat VH"]
    for row in result["rows"]:
        occupancy = row["axes"]["occupancy"]
        by_hand = mean_std(
            [
                json.loads((sweep / f"experiment=smoke,fusion=mult_concat,occupancy={occupancy},seed={s}" / "metrics.json").read_text())["moda"]
                for s in (0, 1)
            ]
        )
        assert (row["moda"], row["moda_std"]) == pytest.approx(by_hand)
        assert row["seeds"] == ["0", "1"]
    pvh, vh = result["rows"]
    assert pvh["vs"]["fusion=mult_concat,occupancy=pvh"] == "reference"
    test_frames = len((sweep / "experiment=smoke,fusion=mult_concat,occupancy=pvh,seed=0" / "per_frame.csv").read_text().splitlines()) - 1
    for diff in vh["vs"]["fusion=mult_concat,occupancy=pvh"].values():  # frame-only, seeds + frames
        assert diff["frames"] == test_frames and diff["ci_low"] <= diff["ci_high"]
    assert (sweep / "results.png").stat().st_size > 0
    assert "Mult & Concat VH | 2 |" in (sweep / "results.md").read_text()

    # The result files alone (what a repository commits), as `collect out=` copies them, collect
    # to the same tables, and a rerun into them with another data folder (another machine) skips
    # every job: nothing is rendered, trained or tested.
    published = tmp_path / "published"
    run(["collect", str(sweep), f"out={published}"])
    copied = sorted(p.relative_to(published / "jobs") for p in (published / "jobs").rglob("*") if p.is_file())
    assert copied == sorted(Path(j.parent.name) / name for j in jobs for name in ("job.json", "metrics.json", "per_frame.csv"))
    again = run(["collect", str(published), f"out={tmp_path / 'again'}"])
    assert json.loads((tmp_path / "again" / "results.json").read_text())["rows"] == result["rows"], again.stdout
    elsewhere = tmp_path / "other_machine_data"
    rerun = run([*sweep_args(elsewhere, published / "jobs")])
    assert (rerun.stdout + rerun.stderr).count("match its config): skipped") == 4
    assert not elsewhere.exists() and not list((published / "jobs").rglob("*.ckpt"))

    # A job folder whose record says another config is refused by name, not overwritten.
    record = published / "jobs" / "experiment=smoke,fusion=mult_concat,occupancy=pvh,seed=0" / "job.json"
    job = json.loads(record.read_text())
    job["config"]["trainer"]["max_epochs"] = 7
    record.write_text(json.dumps(job))
    refused = run([*sweep_args(elsewhere, published / "jobs")], check=False)
    assert "holds a finished job of another config (differs in trainer.max_epochs)" in refused.stdout + refused.stderr
