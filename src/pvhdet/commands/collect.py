"""``pvhdet collect <sweep dir>``: a sweep's jobs as the paper's tables, with seed statistics.

Reads only each finished job's result files (:data:`pvhdet.commands.jobs.RESULT_FILES`:
``job.json``, ``metrics.json``, ``per_frame.csv``), at any depth under the folder, so it rebuilds
the tables from a sweep folder or from a committed copy of those files alone; a job folder with
``.hydra/`` but no ``job.json`` is listed as unfinished. A job's axes are its config-group choices
and overrides (``job.json``). Two tables:

- **rows**: one per value of every swept axis except ``seed`` (several swept axes give one row per
  combination, never merged); its seeds are aggregated: mean ± standard deviation over seeds of
  MODA, MODP, precision and recall (and MOTA and IDF1 where jobs have tracking scores,
  :data:`pvhdet.commands.jobs.TRACK_METRICS`), and the difference of MODA to each reference row (by default
  the baseline, ``fusion=none``, and the paper's model, ``fusion=mult_concat,occupancy=pvh``)
  with two 95 % bootstrap intervals (:mod:`pvhdet.metrics.statistics`): frame-only, and over
  seeds and blocks of test frames. Rows carry the paper's names and its published numbers (its
  Tables 2 and 3, MultiviewX) beside ours.
- **conditions** (``contrast``): where the sweep holds a treatment row (default: the paper's
  model) and a control row (the baseline) under the same values of the other swept axes (a
  condition: crowd density, cameras, silhouettes, ...), their MODA difference with both intervals
  and one sentence saying whether the hull helps beyond the interval over seeds and frames.
  Axes in ``contrast.control_ignores`` do not change the control (a baseline reads no
  silhouettes): there the control jobs of the same value are taken if the sweep has them, else
  those run without that axis.

Writes ``results.md``, ``results.json``, ``results.png`` (and ``conditions.png`` when there are
conditions) into ``out`` (default: the sweep folder); an ``out`` elsewhere also gets a copy of
every finished job's result files under ``out/jobs/<job>/``, so that it can be committed and
collected again on its own.
"""

from __future__ import annotations

import json
import logging
import shutil
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pvhdet.commands.jobs import RESULT_FILES, TRACK_METRICS, job_axes, read_job
from pvhdet.errors import ConfigError
from pvhdet.metrics import mean_std, read_per_frame
from pvhdet.metrics.statistics import BLOCK_FRAMES, hierarchical_difference, paired_difference, seed_difference
from pvhdet.viz import ablation_figure, conditions_figure

log = logging.getLogger(__name__)
COLUMNS = ("moda", "modp", "precision", "recall")
TRACK_COLUMNS = ("MOTA", "IDF1")  # of track_metrics.json, ratios (shown in percent)
FUSION_NAMES = {"none": "Baseline", "concat": "Concat", "mult": "Mult", "mult_add": "Mult & Add", "mult_concat": "Mult & Concat"}
HULL_NAMES = {"pvh": "PVH", "visual_hull": "VH", "pvh_min2": "PVH (>= 2 views)"}
# The default references of the Δ columns: the baseline (the fusion table) and the paper's model
# (the hull table); those without jobs in the sweep are left out.
REFERENCES = ("fusion=none", "fusion=mult_concat,occupancy=pvh")
# The default contrast of the conditions table: the paper's model against the baseline, which reads no
# silhouettes, so neither the masks it trains with (masks) nor those it is tested with (test_masks) change it.
CONTRAST = {"treatment": "fusion=mult_concat,occupancy=pvh", "control": "fusion=none", "control_ignores": ["masks", "test_masks"]}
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
    """One record per job folder under ``sweep`` (at any depth): its name (the folder relative to
    ``sweep``), and for a finished one its axes, metrics, per-frame rows, wall time, machine and
    tracking scores (None without ``track_metrics.json``)."""
    folders = {p.parent for p in sweep.glob("**/job.json")} | {p.parent.parent for p in sweep.glob("**/.hydra/hydra.yaml")}
    jobs = []
    for folder in sorted(folders):
        job = read_job(folder)
        done = job is not None and all((folder / name).is_file() for name in RESULT_FILES)
        record = {"job": str(folder.relative_to(sweep)), "folder": folder, "finished": done}
        if done:
            record |= {
                "axes": job_axes(job), "wall_s": job.get("wall_s"), "machine": job.get("machine"),
                "metrics": json.loads((folder / "metrics.json").read_text()), "per_frame": read_per_frame(folder / "per_frame.csv"),
                "tracking": json.loads((folder / TRACK_METRICS).read_text()) if (folder / TRACK_METRICS).is_file() else None,
            }  # fmt: skip
        jobs.append(record)
    if not jobs:
        raise ConfigError(f"no job folders (*/job.json or */.hydra/hydra.yaml) under {sweep}")
    return jobs


def swept_axes(jobs: list[dict]) -> list[str]:
    """The axes whose value differs between jobs (an axis a job lacks counts as a value), seed last."""
    keys = sorted({k for j in jobs for k in j["axes"]})
    varying = [k for k in keys if len({j["axes"].get(k) for j in jobs}) > 1]
    return sorted(varying, key=lambda k: (k == "seed", k))


def row_label(axes: dict[str, str | None], swept: list[str]) -> str:
    """The paper's name of a row ("Baseline", "Mult & Concat PVH", "Mult & Concat VH"), then the
    values of its other swept axes."""
    fusion, occupancy = axes.get("fusion"), axes.get("occupancy")
    names = []
    if "fusion" in swept or "occupancy" in swept:
        if fusion == "none":
            names.append("Baseline")
        else:
            names.append(f"{FUSION_NAMES.get(fusion, f'fusion={fusion}')} {HULL_NAMES.get(occupancy, f'occupancy={occupancy}')}")
    names += [f"{k}={axes[k]}" for k in swept if k not in ("fusion", "occupancy", "seed") and axes.get(k) is not None]
    return ", ".join(names) or "all jobs"


def selector_keys(selector: str) -> list[str]:
    return [part.split("=", 1)[0] for part in selector.split(",")]


def selects(axes: dict[str, str], selector: str) -> bool:
    """Whether a job's axes match ``selector`` ("key=value[,key=value...]")."""
    return all(axes.get(k) == v for k, v in (part.split("=", 1) for part in selector.split(",")))


def seed_of(job: dict) -> str:
    """A job's seed label ("0" for a job without a seed axis)."""
    return job["axes"].get("seed", "0")


def by_seed(jobs: list[dict]) -> dict[str, object]:
    """The jobs' per-frame rows keyed by seed (one job per seed)."""
    rows = {seed_of(j): j["per_frame"] for j in jobs}
    if len(rows) != len(jobs):
        raise ConfigError(f"two jobs with one seed in one row: {', '.join(j['job'] for j in jobs)}")
    return rows


def condition_axes(swept: list[str], selectors: list[str]) -> list[str]:
    """The swept axes that make a condition: all but ``seed`` and the keys the selectors name."""
    named = {k for s in selectors for k in selector_keys(s)}
    return [k for k in swept if k != "seed" and k not in named]


def matching(jobs: list[dict], selector: str, values: dict[str, str | None], ignores: set[str]) -> list[dict]:
    """The jobs of ``selector`` under the condition ``values``; on an axis of ``ignores`` (one that
    does not change these jobs) those of the same value if there are any, else those without it."""
    same = [j for j in jobs if selects(j["axes"], selector) and all(j["axes"].get(k) == v for k, v in values.items() if k not in ignores)]
    for k in sorted(ignores & set(values)):
        own = [j for j in same if j["axes"].get(k) == values[k]]
        same = own or [j for j in same if j["axes"].get(k) is None]
    return same


def differences(runs: list[dict], reference: list[dict], resamples: int, block_frames: int) -> dict:
    """MODA of ``runs`` minus ``reference`` (job records) with both intervals."""
    return {
        "frame_only": paired_difference([j["per_frame"] for j in runs], [j["per_frame"] for j in reference], "moda", resamples),
        "hierarchical": hierarchical_difference(by_seed(runs), by_seed(reference), "moda", resamples, block_frames),
    }


def rows_of(finished: list[dict], swept: list[str], references: list[str], contrast: dict, resamples: int, block_frames: int) -> list[dict]:
    """The main table's rows; each row's reference jobs are those of the same condition (:func:`matching`)."""
    row_axes = [k for k in swept if k != "seed"]
    cond_axes = condition_axes(swept, [*references, contrast["treatment"], contrast["control"]])
    ignores = set(contrast.get("control_ignores") or [])
    groups: dict[tuple, list[dict]] = {}
    for j in finished:
        groups.setdefault(tuple(j["axes"].get(k) for k in row_axes), []).append(j)
    rows = []
    for key, members in groups.items():
        axes = dict(zip(row_axes, key))
        row = {"label": row_label(members[0]["axes"], swept), "axes": axes, "seeds": sorted(by_seed(members))}
        for c in COLUMNS:
            row[c], row[f"{c}_std"] = mean_std([m["metrics"][c] for m in members])
        tracked = [m["tracking"] for m in members if m["tracking"]]
        row["tracking"] = {c: mean_std([100 * t[c] for t in tracked]) for c in TRACK_COLUMNS} | {"seeds": len(tracked)} if tracked else None
        fusion = members[0]["axes"].get("fusion")
        paper = PAPER.get((fusion, members[0]["axes"].get("occupancy") if fusion != "none" else "pvh"))
        row["paper"] = dict(zip(COLUMNS, paper)) if paper else None
        row["vs"] = {}
        for ref in references:
            jobs = matching(finished, ref, {k: axes[k] for k in cond_axes}, ignores)
            row["vs"][ref] = "reference" if selects(members[0]["axes"], ref) else differences(members, jobs, resamples, block_frames) if jobs else "-"
        rows.append(row)
    order = list(FUSION_NAMES) + list(HULL_NAMES)
    rows.sort(key=lambda r: [order.index(v) if v in order else len(order) for v in r["axes"].values() if v is not None])
    return rows


def verdict(d: dict) -> str:
    """One sentence on a condition's difference: beyond the interval over seeds and frames, or not."""
    h = d["hierarchical"]
    if h is None:
        f = d["frame_only"]
        return (
            f"not decided: fewer than 2 seeds on a side, so there is no interval over seeds; the frame-only interval "
            f"[{f['ci_low']:+.2f}, {f['ci_high']:+.2f}] leaves training variance out."
        )
    span = f"{h['difference']:+.2f} [{h['ci_low']:+.2f}, {h['ci_high']:+.2f}]"
    if h["ci_low"] > 0:
        return f"the hull helps: {span}, beyond the interval over seeds and test frames."
    if h["ci_high"] < 0:
        return f"the hull hurts: {span}, beyond the interval over seeds and test frames."
    return f"not resolved: {span} includes 0, so a difference this size cannot be told from seed and test-frame noise."


def tracking_differences(jobs: list[dict], controls: list[dict]) -> dict | None:
    """MOTA and IDF1 (percent) of ``jobs`` minus ``controls``, paired by seed with a t interval over
    the seeds (:func:`~pvhdet.metrics.statistics.seed_difference`); None unless at least two seeds
    have tracking scores on both sides."""

    def per_seed(runs: list[dict], column: str) -> dict[str, float]:
        return {seed_of(j): 100 * j["tracking"][column] for j in runs if j["tracking"]}

    found = {c: seed_difference(per_seed(jobs, c), per_seed(controls, c)) for c in TRACK_COLUMNS}
    return found if all(found.values()) else None


def conditions_of(finished: list[dict], swept: list[str], contrast: dict, resamples: int, block_frames: int) -> list[dict]:
    """The conditions table (module docstring): treatment minus control per condition."""
    axes = condition_axes(swept, [contrast["treatment"], contrast["control"]])
    ignores = set(contrast.get("control_ignores") or [])
    treated: dict[tuple, list[dict]] = {}
    for j in finished:
        if selects(j["axes"], contrast["treatment"]):
            treated.setdefault(tuple(j["axes"].get(k) for k in axes), []).append(j)
    out = []
    for key, jobs in sorted(treated.items(), key=lambda kv: [(v is not None, str(v)) for v in kv[0]]):
        values = dict(zip(axes, key))
        controls = matching(finished, contrast["control"], values, ignores)
        if not controls:
            continue
        d = differences(jobs, controls, resamples, block_frames)
        label = ", ".join(f"{k}={v}" for k, v in values.items() if v is not None) or "default"
        out.append({
            "condition": label, "axes": values, "treatment_seeds": sorted(by_seed(jobs)), "control_seeds": sorted(by_seed(controls)),
            "treatment_moda": mean_std([j["metrics"]["moda"] for j in jobs])[0], "control_moda": mean_std([c["metrics"]["moda"] for c in controls])[0],
            **d, "verdict": verdict(d), "tracking": tracking_differences(jobs, controls),
        })  # fmt: skip
    return out


def collect(
    sweep: Path, references: list[str] | None = None, resamples: int = 2000, block_frames: int = BLOCK_FRAMES, contrast: dict | None = None
) -> dict:
    """The sweep's rows, its conditions and its unfinished jobs (module docstring)."""
    jobs = load_jobs(sweep)
    finished = [j for j in jobs if j["finished"]]
    swept = swept_axes(finished) if finished else []
    contrast = contrast or CONTRAST
    refs = [r for r in references or REFERENCES if any(selects(j["axes"], r) for j in finished)]
    return {
        "sweep": str(sweep), "swept": swept, "references": refs, "rows": rows_of(finished, swept, refs, contrast, resamples, block_frames),
        "contrast": contrast, "conditions": conditions_of(finished, swept, contrast, resamples, block_frames),
        "method": {"resamples": resamples, "block_frames": block_frames, "interval": "95 % percentile bootstrap", "bootstrap_seed": 0},
        "jobs": [{"job": j["job"], "wall_s": j["wall_s"], "machine": j["machine"], "moda": j["metrics"]["moda"]} for j in finished],
        "unfinished": [j["job"] for j in jobs if not j["finished"]],
    }  # fmt: skip


def tracking_cell(row: dict, column: str) -> str:
    """A row's MOTA or IDF1 in percent, mean ± std over its tracked seeds (counted where not all are)."""
    t = row["tracking"]
    if not t:
        return "-"
    mean, std = t[column]
    spread = f" ± {std:.1f}" if t["seeds"] > 1 else ""  # one seed has no spread to show
    return f"{mean:.1f}{spread}" + (f" ({t['seeds']} of {len(row['seeds'])} seeds)" if t["seeds"] < len(row["seeds"]) else "")


def interval(d: dict | None) -> str:
    return "-" if d is None else f"[{d['ci_low']:+.2f}, {d['ci_high']:+.2f}]"


def method_text(result: dict) -> list[str]:
    """The paragraph results.md opens with: what ± and the two intervals are, and how they were drawn."""
    m = result["method"]
    found = [c["hierarchical"] for c in result["conditions"]] + [
        v["hierarchical"] for r in result["rows"] for v in r["vs"].values() if isinstance(v, dict)
    ]
    sets = sorted({(d["frames"], d["scenes"], d["blocks"]) for d in found if d}, reverse=True)  # one per set of test frames
    described = [
        f"{f} test frames in {s} scene(s): {b} block{'s' if b != 1 else ''}"
        + (" (one block: its frames are not resampled, only the seeds)" if b == 1 else "")
        for f, s, b in sets
    ]
    blocks = f" ({'; '.join(described)})" if described else ""
    return [
        f"± is the standard deviation over seeds (a row of one seed has none). Δ MODA is the MODA difference to the reference row, the counts pooled over "
        f"seeds, with two {m['interval']} intervals of {m['resamples']} resamples each (bootstrap seed {m['bootstrap_seed']}): "
        "**frame-only** (test frames resampled one by one, paired across rows and seeds, the trained models kept: training "
        "variance left out) and **seeds + frames** (each resample also draws the seeds with replacement, paired by seed label, "
        f"and draws the test frames in blocks of {m['block_frames']} consecutive frames of one test scene{blocks}). "
        "A difference whose seeds + frames interval contains 0 is not resolved.",
        "",
    ]


def markdown(result: dict) -> str:
    """The tables: rows (mean ± std, Δ MODA with both intervals, the paper's numbers), conditions
    (treatment minus control with both intervals and a verdict), jobs, unfinished jobs."""
    refs = result["references"]
    tracked = any(r["tracking"] for r in result["rows"])
    lines = [
        *method_text(result),
        "| Configuration | seeds | MODA | MODP | Precision | Recall | "
        + ("MOTA | IDF1 | " if tracked else "")
        + " | ".join(f"Δ MODA vs `{r}` [frame-only] [seeds + frames]" for r in refs)
        + " | paper MODA / MODP / Prec. / Recall |",
        "|---|---|---|---|---|---|" + "---|" * (len(refs) + 2 * tracked) + "---|",
    ]
    for r in result["rows"]:
        cells = [f"{r[c]:.1f} ± {r[f'{c}_std']:.1f}" if len(r["seeds"]) > 1 else f"{r[c]:.1f}" for c in COLUMNS]  # one seed: no spread
        cells += [tracking_cell(r, c) for c in TRACK_COLUMNS] if tracked else []
        for ref in refs:
            d = r["vs"][ref]
            cells.append(
                d if isinstance(d, str) else f"{d['frame_only']['difference']:+.2f} {interval(d['frame_only'])} {interval(d['hierarchical'])}"
            )
        paper = " / ".join(f"{r['paper'][c]:.1f}" for c in COLUMNS) if r["paper"] else "-"
        lines.append(f"| {r['label']} | {len(r['seeds'])} | " + " | ".join(cells) + f" | {paper} |")
    if result["conditions"]:
        c = result["contrast"]
        lines += [
            "",
            f"**Where the hull helps**: `{c['treatment']}` minus `{c['control']}` per condition (the other swept axes).",
            "",
            "| Condition | seeds (treatment / control) | MODA treatment | MODA control | Δ MODA | frame-only | seeds + frames |",
            "|---|---|---|---|---|---|---|",
        ]
        for k in result["conditions"]:
            lines.append(
                f"| {k['condition']} | {len(k['treatment_seeds'])} / {len(k['control_seeds'])} | {k['treatment_moda']:.1f} | {k['control_moda']:.1f} "
                f"| {k['frame_only']['difference']:+.2f} | {interval(k['frame_only'])} | {interval(k['hierarchical'])} |"
            )
        lines += [""] + [f"- **{k['condition']}**: {k['verdict']}" for k in result["conditions"]]
        tracked_conditions = [k for k in result["conditions"] if k["tracking"]]
        if tracked_conditions:
            lines += [
                "",
                "**Tracking** (each job's test detections tracked, `track_metrics.json`): treatment minus control, paired by seed, "
                "with a 95 % t interval over the seeds (tracking scores are not sums over frames, so frames are not resampled).",
                "",
                "| Condition | seeds | Δ MOTA | interval | Δ IDF1 | interval |",
                "|---|---|---|---|---|---|",
            ]
            for k in tracked_conditions:
                m, i = k["tracking"]["MOTA"], k["tracking"]["IDF1"]
                lines.append(f"| {k['condition']} | {m['seeds']} | {m['difference']:+.2f} | {interval(m)} | {i['difference']:+.2f} | {interval(i)} |")
    lines += ["", "| Job | MODA | wall time (min) | machine |", "|---|---|---|---|"]
    for j in result["jobs"]:
        m = j["machine"] or {}
        where = f"{m.get('cpu', '?')}, {m.get('threads', '?')} threads" + (f", {m['gpu']}" if m.get("gpu") else "") if m else "-"
        minutes = f"{j['wall_s'] / 60:.1f}" if j["wall_s"] else "-"
        lines.append(f"| {j['job']} | {j['moda']:.1f} | {minutes} | {where} |")
    if result["unfinished"]:
        lines += ["", f"Unfinished jobs (not in the tables): {', '.join(result['unfinished'])}"]
    return "\n".join(lines) + "\n"


def copy_result_files(jobs: list[dict], out: Path) -> int:
    """Copy every finished job's result files to ``out/jobs/<job>/``; returns the number of jobs.
    A job already there (a sweep run into ``out/jobs``, as the README's commands do) is left as it is."""
    finished = [j for j in jobs if j["finished"]]
    for j in finished:
        target = out / "jobs" / j["job"]
        if target.resolve() == j["folder"].resolve():
            continue
        target.mkdir(parents=True, exist_ok=True)
        for name in RESULT_FILES + ((TRACK_METRICS,) if j["tracking"] else ()):
            shutil.copyfile(j["folder"] / name, target / name)
    return len(finished)


def main(cfg: DictConfig) -> dict:
    sweep = Path(cfg.dir)
    contrast = OmegaConf.to_container(cfg.contrast) if cfg.get("contrast") else None
    result = collect(sweep, list(cfg.references) if cfg.get("references") else None, cfg.resamples, cfg.block_frames, contrast)
    out = Path(cfg.out) if cfg.get("out") else sweep
    out.mkdir(parents=True, exist_ok=True)
    if out.resolve() != sweep.resolve():
        log.info("result files of %d jobs in %s", copy_result_files(load_jobs(sweep), out), out / "jobs")
    table = markdown(result)
    print(table)
    (out / "results.md").write_text(table)
    (out / "results.json").write_text(json.dumps(result, indent=2))
    ablation_figure(result["rows"], out / "results.png", f"{sweep.name}: MODA, mean ± std over seeds (paper: x)")
    if result["conditions"]:
        conditions_figure(
            result["conditions"], out / "conditions.png", f"{sweep.name}: {result['contrast']['treatment']} - {result['contrast']['control']}"
        )
    log.info("collected %d rows and %d conditions into %s", len(result["rows"]), len(result["conditions"]), out)
    return result
