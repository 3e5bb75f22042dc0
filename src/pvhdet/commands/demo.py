"""``pvhdet demo``: the paper's comparison on a laptop.

Renders the synthetic Wildtrack-rig dataset (once, cached under ``paths.data_dir``), trains the
baseline (3D feature pulling, no occupancy) and the paper's model (PVH, multiply-and-concatenate)
with the CPU configuration, tests both, prints the table in the layout of the paper's results
table and writes it (``results.md``, ``results.json``) with figures into the run folder.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from hydra import compose
from omegaconf import DictConfig
from rich.console import Console
from rich.table import Table

from pvhdet.commands.build import build_datamodule, load_checkpoint
from pvhdet.commands.fit import main as fit

COLUMNS = ("moda", "modp", "precision", "recall")


def run_config(cfg: DictConfig, name: str, overrides: list[str], out: Path) -> DictConfig:
    """The fit config of one demo model: the profile's experiment plus the model's overrides."""
    return compose(
        "config",
        overrides=[
            f"experiment={cfg.profile.experiment}",
            *cfg.profile.overrides,
            *overrides,
            f"paths.data_dir={cfg.paths.data_dir}",
            f"paths.output_dir={out / name}",
            f"seed={cfg.seed}",
            "task_name=demo",
        ],
    )


def table_rows(results: dict[str, dict], labels: dict[str, str]) -> list[list[str]]:
    """One row of cells per model: label, the four metrics, train time."""
    return [[labels[name], *(f"{r[c]:.1f}" for c in COLUMNS), f"{r['train_s'] / 60:.1f} min"] for name, r in results.items()]


def markdown_table(rows: list[list[str]]) -> str:
    lines = ["| Method | MODA | MODP | Precision | Recall | train time |", "|---|---|---|---|---|---|"]
    return "\n".join(lines + ["| " + " | ".join(row) + " |" for row in rows])


def main(cfg: DictConfig) -> dict:
    out = Path(cfg.paths.output_dir)
    results, run_cfgs = {}, {}
    for name, spec in cfg.models.items():
        run_cfgs[name] = run_config(cfg, name, list(spec.overrides), out)
        start = time.perf_counter()
        metrics = fit(run_cfgs[name])
        results[name] = {**{c: float(metrics[c]) for c in COLUMNS}, "train_s": time.perf_counter() - start}
    rows = table_rows(results, {name: spec.label for name, spec in cfg.models.items()})
    table = Table(title=f"pvhdet demo ({cfg.profile.name} profile): synthetic Wildtrack rig, test split")
    for col in ("Method", "MODA", "MODP", "Precision", "Recall", "time"):
        table.add_column(col, justify="left" if col == "Method" else "right")
    for row in rows:
        table.add_row(*row)
    Console().print(table)
    (out / "results.md").write_text(markdown_table(rows) + "\n")
    (out / "results.json").write_text(json.dumps({"profile": cfg.profile.name, "results": results}, indent=2))
    figures = draw_figures(cfg, run_cfgs, out)
    Console().print(f"results and {len(figures)} figures in {out}")
    return results


def draw_figures(cfg: DictConfig, run_cfgs: dict[str, DictConfig], out: Path) -> list[Path]:
    """Best checkpoints of every model on a few test frames: heatmaps, views, occupancy volume."""
    from pvhdet.viz.inspect import sample_figures

    modules = {}
    for name, run_cfg in run_cfgs.items():
        ckpt = next((Path(run_cfg.paths.output_dir) / "checkpoints").glob("epoch*.ckpt"), None)
        ckpt = ckpt or Path(run_cfg.paths.output_dir) / "checkpoints" / "last.ckpt"
        modules[name] = load_checkpoint(ckpt).eval()
    dm = build_datamodule(run_cfgs[list(run_cfgs)[-1]])
    dm.serve(modules[list(run_cfgs)[-1]].net)
    dm.setup("test")
    test = dm.datasets["test"]
    paths = []
    for i in sorted({0, len(test) // 2}):
        paths += sample_figures(modules, test[i], out / "figures", "test")
    return paths
