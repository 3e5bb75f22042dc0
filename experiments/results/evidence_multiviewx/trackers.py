"""The three trackers on the sweep's own detections (README, Tracking: "on the synthetic MultiviewX sweep").

``python experiments/results/evidence_multiviewx/trackers.py <jobs dir> <condition> [...]``

For every job of the named conditions (folder names starting with ``<condition>,``, e.g.
``+cameras=two``) that still has its test detections (``detections.csv``: written by the job, not
committed), runs ``pvhdet track`` with ``tracker=offline``, ``online`` and ``nearest`` on them
(the held-out test scenes, ``data=synthetic_multiviewx_scenes``: each scene tracked on its own,
scored by TrackEval at 1 m against the rendered walkers' identities), then writes
``trackers.json`` (every job's metrics per tracker) and ``trackers.md`` (mean +- standard
deviation over seeds per condition, model and tracker) beside this file. A job already in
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


def job_key(job: Path) -> tuple[str, str, int]:
    """(condition, model, seed) of a sweep job folder named by its overrides."""
    parts = dict(p.split("=", 1) for p in job.name.split(","))
    condition = ",".join(f"{k.lstrip('+')}={v}" for k, v in parts.items() if k not in ("experiment", "fusion", "occupancy", "seed"))
    model = "Mult & Concat PVH" if parts["fusion"] == "mult_concat" else "Baseline"
    return condition or "default", model, int(parts["seed"])


def paired(a: dict[int, float], b: dict[int, float]) -> str:
    """``a - b`` by seed: ``mean [95 % Student t interval over the seeds]`` (``seed_difference``)."""
    d = seed_difference(a, b)
    return "-" if d is None else f"{d['difference']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]"


def table(results: dict[str, dict[str, dict]]) -> str:
    """trackers.md: one row per condition, model and tracker (mean +- std over the seeds), then
    the offline tracker minus each other one, paired by seed."""
    groups: dict[tuple[str, str, str], dict[int, dict]] = {}  # -> {seed: metrics}
    for name in sorted(results, key=lambda n: job_key(Path(n))):
        condition, model, seed = job_key(Path(name))
        for tracker in TRACKERS:
            groups.setdefault((condition, model, tracker), {})[seed] = results[name][tracker]
    lines = [
        "The sweep's test detections (400 frames in 10 held-out scenes, 16,000 people a job) tracked by each tracker,",
        "scored by TrackEval at 1 m; mean +- standard deviation over the seeds (written by trackers.py).",
        "",
        "| condition | model | tracker | seeds | HOTA | MOTA | IDF1 | IDSW |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for (condition, model, tracker), rows in groups.items():
        cells = []
        for metric, scale in COLUMNS:
            v = np.array([r[metric] for r in rows.values()]) * scale
            cells.append(f"{v.mean():.1f} ± {v.std(ddof=1):.1f}" if len(v) > 1 else f"{v.mean():.1f}")
        lines.append(f"| {condition} | {model} | `tracker={tracker}` | {len(rows)} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "`tracker=offline` minus the other trackers on the same detections, paired by seed, 95 % Student t interval over the seeds:",
        "",
        "| condition | model | minus | Δ MOTA | Δ IDF1 | Δ IDSW |",
        "|---|---|---|---|---|---|",
    ]
    for (condition, model, tracker), rows in groups.items():
        if tracker == "offline":
            continue
        offline = groups[condition, model, "offline"]
        cells = [paired(*({k: r[m] * scale for k, r in g.items()} for g in (offline, rows))) for m, scale in COLUMNS[1:]]
        lines.append(f"| {condition} | {model} | `tracker={tracker}` | " + " | ".join(cells) + " |")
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
    (HERE / "trackers.md").write_text(table(results))
    print(table(results))


if __name__ == "__main__":
    main()
