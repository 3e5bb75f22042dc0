"""The three trackers on the sweep's own detections (README, Tracking: "on the synthetic MultiviewX sweep").

``python experiments/results/evidence_multiviewx/trackers.py <jobs dir> <condition> [...]``

For every job of the named conditions (folder names starting with ``<condition>,``, e.g.
``+cameras=two``) that still has its test detections (``detections.csv``: written by the job, not
committed), runs ``pvhdet track`` with ``tracker=offline``, ``online`` and ``nearest`` on them
(the held-out test scenes, ``data=synthetic_multiviewx_scenes``: each scene tracked on its own,
scored by TrackEval at 1 m against the rendered walkers' identities), then writes
``trackers.json`` (every job's metrics per tracker) and ``trackers.md`` (mean +- standard
deviation over seeds per row of the sweep, labelled as ``pvhdet collect`` does, and tracker)
beside this file. A job already in
``trackers.json`` is not tracked again, so the file grows as jobs finish; ``--rebuild`` only
rewrites ``trackers.md`` from ``trackers.json``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from pvhdet.commands.collect import row_label, swept_axes
from pvhdet.commands.jobs import job_axes, read_job
from pvhdet.metrics.statistics import seed_difference

HERE = Path(__file__).resolve().parent
TRACKERS = ("offline", "online", "nearest")
COLUMNS = (("HOTA", 100), ("MOTA", 100), ("IDF1", 100), ("IDSW", 1))  # (metric, scale)


def track(detections: Path, tracker: str) -> dict:
    """``pvhdet track``'s metrics (``track_metrics.json``) for one detections file and tracker."""
    with tempfile.TemporaryDirectory() as out:
        run = subprocess.run(
            [sys.executable, "-m", "pvhdet", "track", f"detections='{detections}'", "data=synthetic_multiviewx_scenes",
             f"tracker={tracker}", f"hydra.run.dir='{out}'"],
            capture_output=True, text=True,
        )  # fmt: skip
        if run.returncode:
            raise SystemExit(f"pvhdet track tracker={tracker} failed on {detections}:\n{run.stderr[-2000:]}")
        return json.loads((Path(out) / "track_metrics.json").read_text())


def paired(a: dict[str, float], b: dict[str, float]) -> str:
    """``a - b`` by seed: ``mean [95 % Student t interval over the seeds]`` (``seed_difference``)."""
    d = seed_difference(a, b)
    return "-" if d is None else f"{d['difference']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]"


def table(results: dict[str, dict[str, dict]], jobs: Path) -> str:
    """trackers.md: one row per job row of the sweep (``pvhdet collect``'s label, from each job's
    ``job.json``) and tracker, mean +- std over the seeds; then the offline tracker minus each
    other one, paired by seed."""
    axes = {name: job_axes(read_job(jobs / name)) for name in results}
    swept = swept_axes([{"axes": a} for a in axes.values()])
    groups: dict[tuple[str, str], dict[str, dict]] = {}  # (row, tracker) -> {seed: metrics}
    for name in sorted(results, key=lambda n: row_label(axes[n], swept)):
        for tracker in TRACKERS:
            groups.setdefault((row_label(axes[name], swept), tracker), {})[axes[name]["seed"]] = results[name][tracker]
    lines = [
        "The sweep's test detections (400 frames in 10 held-out scenes, 16,000 people a job) tracked by each tracker,",
        "scored by TrackEval at 1 m; mean +- standard deviation over the seeds (written by trackers.py).",
        "",
        "| row | tracker | seeds | HOTA | MOTA | IDF1 | IDSW |",
        "|---|---|---|---|---|---|---|",
    ]
    for (row, tracker), runs in groups.items():
        cells = []
        for metric, scale in COLUMNS:
            v = np.array([r[metric] for r in runs.values()]) * scale
            cells.append(f"{v.mean():.1f} ± {v.std(ddof=1):.1f}" if len(v) > 1 else f"{v.mean():.1f}")
        lines.append(f"| {row} | `tracker={tracker}` | {len(runs)} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "`tracker=offline` minus the other trackers on the same detections, paired by seed, 95 % Student t interval over the seeds:",
        "",
        "| row | minus | Δ MOTA | Δ IDF1 | Δ IDSW |",
        "|---|---|---|---|---|",
    ]
    for (row, tracker), runs in groups.items():
        if tracker == "offline":
            continue
        offline = groups[row, "offline"]
        cells = [paired(*({k: r[m] * scale for k, r in g.items()} for g in (offline, runs))) for m, scale in COLUMNS[1:]]
        lines.append(f"| {row} | `tracker={tracker}` | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("jobs", type=Path)
    parser.add_argument("conditions", nargs="*")
    parser.add_argument("--rebuild", action="store_true")
    args = parser.parse_args(argv)
    out = HERE / "trackers.json"
    results = json.loads(out.read_text()) if out.exists() else {}
    if not args.rebuild:
        jobs = [j for c in args.conditions for j in sorted(args.jobs.glob(f"{c},*")) if (j / "detections.csv").is_file()]
        for job in jobs:
            if job.name not in results:
                results[job.name] = {t: track(job / "detections.csv", t) for t in TRACKERS}
                out.write_text(json.dumps(results, indent=1, sort_keys=True) + "\n")
                print("tracked", job.name, flush=True)
    text = table(results, args.jobs)
    (HERE / "trackers.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
