"""A seeded ablation sweep at smoke size: interrupted, resumed, collected into a table."""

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


def test_sweep_resumes_after_a_kill_and_collects_seed_statistics(data_dir, tmp_path):
    sweep = tmp_path / "sweep"
    proc = subprocess.Popen([sys.executable, "-m", "pvhdet.cli", *sweep_args(data_dir, sweep)], cwd=REPO, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)  # fmt: skip
    deadline = time.monotonic() + 600
    while not list(sweep.glob("*/metrics.json")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)  # mid-sweep: one job finished, the next one started
    proc.wait()
    first = list(sweep.glob("*/metrics.json"))
    assert len(first) == 1, "the sweep should be killed after its first job"
    stamp = first[0].stat().st_mtime_ns

    out = run(sweep_args(data_dir, sweep), timeout=900)
    assert "finished before (metrics.json): skipped" in out.stdout + out.stderr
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
    diff = vh["vs"]["fusion=mult_concat,occupancy=pvh"]
    test_frames = len((sweep / "experiment=smoke,fusion=mult_concat,occupancy=pvh,seed=0" / "per_frame.csv").read_text().splitlines()) - 1
    assert diff["frames"] == test_frames and diff["ci_low"] <= diff["ci_high"]
    assert (sweep / "results.png").stat().st_size > 0
    assert "Mult & Concat VH | 2 |" in (sweep / "results.md").read_text()
