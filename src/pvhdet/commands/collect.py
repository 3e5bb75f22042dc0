"""``pvhdet collect <sweep dir>``: a sweep's jobs as the paper's tables, with seed statistics.

Each finished job folder holds ``.hydra/hydra.yaml`` (Hydra's recorded config-group choices and
the job's overrides), ``metrics.json``, ``per_frame.csv`` and ``job.json`` (wall time, machine). A row is one value of every swept
axis except ``seed`` (several swept axes give one row per combination, never merged); its seeds
are aggregated: mean ± standard deviation over seeds of MODA, MODP, precision and recall, and
the paired difference of MODA to each reference row (by default the baseline, ``fusion=none``,
and the paper's model, ``fusion=mult_concat,occupancy=pvh``) with a 95 % bootstrap interval over
test frames, pooled over seeds (:func:`pvhdet.metrics.paired_difference`). Rows carry the paper's names and its published
numbers (its Tables 2 and 3, MultiviewX) beside ours. Writes ``results.md``, ``results.json`` and
``results.png`` into ``out`` (default: the sweep folder).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

import yaml
from omegaconf import DictConfig

from pvhdet.errors import ConfigError
from pvhdet.metrics import mean_std, paired_difference, read_per_frame
from pvhdet.viz import ablation_figure

log = logging.getLogger(__name__)
COLUMNS = ("moda", "modp", "precision", "recall")
FUSION_NAMES = {"none": "Baseline", "concat": "Concat", "mult": "Mult", "mult_add": "Mult & Add", "mult_concat": "Mult & Concat"}
HULL_NAMES = {"pvh": "PVH", "visual_hull": "VH", "pvh_min2": "PVH (>= 2 views)"}
# The default references of the Δ columns: the baseline (the fusion table) and the paper's model
# (the hull table); those without jobs in the sweep are left out.
REFERENCES = ("fusion=none", "fusion=mult_concat,occupancy=pvh")
# The paper's MultiviewX numbers (MODA, MODP, precision, recall): its fusion table (Table 2) and
# its hull table (Table 3); keyed by (fusion, occupancy); its "+PVH" is Mult & Concat.
PAPER = {
    ("none", "pvh"): (96.8, 94.7, 99.5, 97.3),
    ("concat", "pvh"): (97.1, 94.5, 99.4, 97.7),
    ("mult", "pvh"): (93.8, 94.3, 99.4, 94.4),
    ("mult_add", "pvh"): (97.2, 94.4, 99.5, 97.7),
    ("mult_concat", "pvh"): (97.3, 95.0, 99.5, 97.9),
    ("mult_concat", "visual_hull"): (97.1, 94.8, 99.4, 97.7),
}


def load_jobs(sweep: Path) -> list[dict]:
    """One record per job folder (at any depth) with a ``.hydra/hydra.yaml``: its axes (config-group
    choices and overrides, without ``+sweep=``), metrics and per-frame rows (None when unfinished)."""
    jobs = []
    for hydra_file in sorted(sweep.glob("**/.hydra/hydra.yaml")):
        folder = hydra_file.parent.parent
        recorded = yaml.safe_load(hydra_file.read_text())["hydra"]
        axes = {k: str(v) for k, v in recorded["runtime"]["choices"].items() if not k.startswith("hydra/") and k != "sweep"}
        axes |= dict(o.lstrip("+~").split("=", 1) for o in recorded["overrides"]["task"] if "=" in o and not o.lstrip("+~").startswith("sweep="))
        done = (folder / "metrics.json").is_file() and (folder / "per_frame.csv").is_file()
        run = json.loads((folder / "job.json").read_text()) if (folder / "job.json").is_file() else {}
        jobs.append({
            "job": str(folder.relative_to(sweep)), "axes": axes, "wall_s": run.get("wall_s"), "machine": run.get("machine"),
            "metrics": json.loads((folder / "metrics.json").read_text()) if done else None,
            "per_frame": read_per_frame(folder / "per_frame.csv") if done else None,
        })  # fmt: skip
    if not jobs:
        raise ConfigError(f"no Hydra job folders (*/.hydra/hydra.yaml) under {sweep}")
    return jobs


def swept_axes(jobs: list[dict]) -> list[str]:
    """The axes whose value differs between jobs, seed last."""
    keys = sorted({k for j in jobs for k in j["axes"]})
    varying = [k for k in keys if len({j["axes"].get(k) for j in jobs}) > 1]
    return sorted(varying, key=lambda k: (k == "seed", k))


def row_label(axes: dict[str, str], swept: list[str]) -> str:
    """The paper's name of a row ("Baseline", "Mult & Concat PVH", "Mult & Concat VH"), then the
    values of its other swept axes."""
    fusion, occupancy = axes.get("fusion"), axes.get("occupancy")
    names = []
    if "fusion" in swept or "occupancy" in swept:
        if fusion == "none":
            names.append("Baseline")
        else:
            names.append(f"{FUSION_NAMES.get(fusion, f'fusion={fusion}')} {HULL_NAMES.get(occupancy, f'occupancy={occupancy}')}")
    names += [f"{k}={axes[k]}" for k in swept if k not in ("fusion", "occupancy", "seed")]
    return ", ".join(names) or "all jobs"


def selects(axes: dict[str, str], selector: str) -> bool:
    """Whether a job's axes match ``selector`` ("key=value[,key=value...]")."""
    return all(axes.get(k) == v for k, v in (part.split("=", 1) for part in selector.split(",")))


def collect(sweep: Path, references: list[str] | None = None, resamples: int = 2000) -> dict:
    """The sweep's rows (see the module docstring) and its unfinished jobs."""
    jobs = load_jobs(sweep)
    swept = swept_axes(jobs)
    row_axes = [k for k in swept if k != "seed"]
    finished = [j for j in jobs if j["metrics"] is not None]
    groups: dict[tuple, list[dict]] = {}
    for j in finished:
        groups.setdefault(tuple(j["axes"].get(k) for k in row_axes), []).append(j)
    refs = {r: [j["per_frame"] for j in finished if selects(j["axes"], r)] for r in (references or REFERENCES)}
    refs = {r: runs for r, runs in refs.items() if runs}
    rows = []
    for key, members in groups.items():
        axes = members[0]["axes"]
        row = {"label": row_label(axes, swept), "axes": dict(zip(row_axes, key)), "seeds": sorted(m["axes"].get("seed", "0") for m in members)}
        for c in COLUMNS:
            row[c], row[f"{c}_std"] = mean_std([m["metrics"][c] for m in members])
        paper = PAPER.get((axes.get("fusion"), axes.get("occupancy") if axes.get("fusion") != "none" else "pvh"))
        row["paper"] = dict(zip(COLUMNS, paper)) if paper else None
        row["vs"] = {
            r: "reference" if selects(axes, r) else paired_difference([m["per_frame"] for m in members], runs, "moda", resamples)
            for r, runs in refs.items()
        }  # fmt: skip
        rows.append(row)
    order = list(FUSION_NAMES) + list(HULL_NAMES)
    rows.sort(key=lambda r: [order.index(v) if v in order else len(order) for v in r["axes"].values()])
    unfinished = [j["job"] for j in jobs if j["metrics"] is None]
    runs = [{"job": j["job"], "wall_s": j["wall_s"], "machine": j["machine"], "moda": j["metrics"]["moda"]} for j in finished]
    return {"sweep": str(sweep), "swept": swept, "references": list(refs), "rows": rows, "jobs": runs, "unfinished": unfinished}


def markdown(result: dict) -> str:
    """The table: mean ± std over seeds, the paired MODA difference to each reference with its
    95 % interval, the paper's numbers."""
    refs = result["references"]
    lines = [
        "± is the standard deviation over seeds; Δ MODA is the paired difference to the reference row with its 95 % "
        "bootstrap interval over test frames, pooled over seeds: an interval that contains 0 is within noise.",
        "",
        "| Configuration | seeds | MODA | MODP | Precision | Recall | "
        + " | ".join(f"Δ MODA vs `{r}` [95 % CI]" for r in refs)
        + " | paper MODA / MODP / Prec. / Recall |",
        "|---|---|---|---|---|---|" + "---|" * len(refs) + "---|",
    ]
    for r in result["rows"]:
        cells = [f"{r[c]:.1f} ± {r[f'{c}_std']:.1f}" for c in COLUMNS]
        for ref in refs:
            d = r["vs"][ref]
            cells.append(d if isinstance(d, str) else f"{d['difference']:+.2f} [{d['ci_low']:+.2f}, {d['ci_high']:+.2f}]")
        paper = " / ".join(f"{r['paper'][c]:.1f}" for c in COLUMNS) if r["paper"] else "-"
        lines.append(f"| {r['label']} | {len(r['seeds'])} | " + " | ".join(cells) + f" | {paper} |")
    lines += ["", "| Job | MODA | wall time (min) | machine |", "|---|---|---|---|"]
    for j in result["jobs"]:
        m = j["machine"] or {}
        where = f"{m.get('cpu', '?')}, {m.get('threads', '?')} threads" + (f", {m['gpu']}" if m.get("gpu") else "") if m else "-"
        lines.append(
            f"| {j['job']} | {j['moda']:.1f} | {j['wall_s'] / 60:.1f} | {where} |"
            if j["wall_s"]
            else f"| {j['job']} | {j['moda']:.1f} | - | {where} |"
        )
    if result["unfinished"]:
        lines += ["", f"Unfinished jobs (not in the table): {', '.join(result['unfinished'])}"]
    return "\n".join(lines) + "\n"


def main(cfg: DictConfig) -> dict:
    sweep = Path(cfg.dir)
    result = collect(sweep, list(cfg.references) if cfg.get("references") else None, cfg.resamples)
    out = Path(cfg.out) if cfg.get("out") else sweep
    out.mkdir(parents=True, exist_ok=True)
    table = markdown(result)
    print(table)
    (out / "results.md").write_text(table)
    (out / "results.json").write_text(json.dumps(result, indent=2))
    ablation_figure(result["rows"], out / "results.png", f"{sweep.name}: MODA, mean ± std over seeds (paper: x)")
    log.info("collected %d rows into %s", len(result["rows"]), out)
    return result
