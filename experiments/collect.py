"""Collect a Hydra multirun's ``metrics.json`` files into the paper's tables and a bar plot.

    python experiments/collect.py multirun/fit/<date_time> [--out results/]

Each job folder holds ``.hydra/config.yaml`` (which fusion / occupancy it ran) and
``metrics.json`` (written by the test after fit). Rows are named and ordered as in the paper:
Table 2 (fusion: Baseline, Concat PVH, Mult PVH, Mult & Add PVH, Mult & Concat PVH) and Table 3
(occupancy: +VH, +PVH). Writes ``tables.md`` and ``ablation.png``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import yaml

COLUMNS = ("moda", "modp", "precision", "recall")
FUSION_ROWS = {
    "NoFusion": "Baseline",
    "ConcatFusion": "+PVH Concat PVH",
    "MultFusion": "+PVH Mult PVH",
    "MultAddFusion": "+PVH Mult & Add PVH",
    "MultConcatFusion": "+PVH Mult & Concat PVH",
}
HULL_ROWS = {"VisualHull": "+VH", "ProbabilisticVisualHull": "+PVH"}


def load_jobs(sweep: Path) -> list[dict]:
    """One record per finished job: its fusion and occupancy class names and metrics."""
    jobs = []
    for cfg_path in sorted(sweep.glob("*/.hydra/config.yaml")):
        job = cfg_path.parent.parent
        metrics = job / "metrics.json"
        cfg = yaml.safe_load(cfg_path.read_text())
        record = {
            "job": job.name,
            "fusion": cfg["fusion"]["_target_"].rsplit(".", 1)[-1],
            "occupancy": cfg["occupancy"]["_target_"].rsplit(".", 1)[-1],
        }
        if metrics.is_file():
            record.update(json.loads(metrics.read_text()))
        else:
            record["failed"] = True
        jobs.append(record)
    if not jobs:
        raise SystemExit(f"no Hydra job folders (*/.hydra/config.yaml) under {sweep}")
    return jobs


def table(jobs: list[dict], key: str, rows: dict[str, str], title: str) -> str | None:
    """Markdown table of the jobs that vary ``key``, in the paper's row order; None if none do."""
    chosen = {j[key]: j for j in jobs if j[key] in rows}
    if len({j[key] for j in jobs}) < 2:
        return None
    lines = [f"**{title}**", "", "| Configuration | MODA | MODP | Prec. | Recall |", "|---|---|---|---|---|"]
    for cls, label in rows.items():
        if cls in chosen:
            j = chosen[cls]
            cells = ["failed"] * 4 if j.get("failed") else [f"{j[c]:.1f}" for c in COLUMNS]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def bar_plot(jobs: list[dict], path: Path) -> None:
    ok = [j for j in jobs if not j.get("failed")]
    labels = [
        FUSION_ROWS.get(j["fusion"], j["fusion"])
        if j["fusion"] == "NoFusion"
        else f"{HULL_ROWS.get(j['occupancy'], j['occupancy'])} {FUSION_ROWS[j['fusion']].replace('+PVH ', '')}"
        for j in ok
    ]
    fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(ok)), 4))
    width = 0.2
    for i, c in enumerate(COLUMNS):
        ax.bar(
            [k + (i - 1.5) * width for k in range(len(ok))], [j[c] for j in ok], width, label=c.upper() if c in ("moda", "modp") else c.capitalize()
        )
    ax.set_xticks(range(len(ok)), labels, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("%")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def collect(sweep: Path, out: Path) -> str:
    jobs = load_jobs(sweep)
    parts = [
        t
        for t in (
            table(jobs, "fusion", FUSION_ROWS, "PVH integration (the paper's Table 2)"),
            table(jobs, "occupancy", HULL_ROWS, "VH vs PVH (the paper's Table 3)"),
        )
        if t
    ]
    failed = [j["job"] for j in jobs if j.get("failed")]
    if failed:
        parts.append("Failed jobs (no metrics.json): " + ", ".join(failed))
    text = "\n\n".join(parts) + "\n"
    out.mkdir(parents=True, exist_ok=True)
    (out / "tables.md").write_text(text)
    bar_plot(jobs, out / "ablation.png")
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep", type=Path, help="the multirun folder (multirun/fit/<date_time>)")
    parser.add_argument("--out", type=Path, default=None, help="where tables.md and ablation.png go (default: the sweep folder)")
    args = parser.parse_args()
    print(collect(args.sweep, args.out or args.sweep))


if __name__ == "__main__":
    main()
