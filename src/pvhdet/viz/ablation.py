"""An ablation's rows as a figure: MODA mean ± standard deviation over seeds, the paper's number beside it."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from matplotlib.figure import Figure

from pvhdet.viz.save import save_figure


def ablation_figure(rows: Sequence[dict], path: Path, title: str) -> None:
    """``rows``: dicts with ``label``, ``moda``, ``moda_std``, ``seeds`` and ``paper`` (a dict with
    ``moda``, or None), as :func:`pvhdet.commands.collect.collect` returns them. One error bar per
    row (mean ± std over its seeds, the seed count under its label), the paper's MODA as an x."""
    fig = Figure(figsize=(max(5.0, 1.3 * len(rows)), 3.6))
    ax = fig.subplots()
    xs = range(len(rows))
    ax.errorbar(xs, [r["moda"] for r in rows], yerr=[r["moda_std"] for r in rows], fmt="o", capsize=4, label="ours, mean ± std over seeds")
    paper = [(x, r["paper"]["moda"]) for x, r in zip(xs, rows) if r.get("paper")]
    if paper:
        ax.plot(*zip(*paper), "x", color="tab:red", label="paper")
    ax.set_xticks(list(xs), [f"{r['label']}\n({len(r['seeds'])} seeds)" for r in rows], fontsize=7)
    ax.set_ylabel("MODA (%)")
    ax.set_title(title, fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path, dpi=120)
