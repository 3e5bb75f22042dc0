"""An ablation's rows as figures: MODA mean ± standard deviation over seeds with the paper's number
beside it, and the treatment-minus-control MODA difference per condition with its intervals."""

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


def conditions_figure(conditions: Sequence[dict], path: Path, title: str) -> None:
    """``conditions``: dicts as :func:`pvhdet.commands.collect.conditions_of` returns them. One row
    per condition: the MODA difference with its interval over seeds and frames (thick) and its
    frame-only interval (thin), and a line at 0."""
    fig = Figure(figsize=(6.0, 1.0 + 0.45 * len(conditions)))
    ax = fig.subplots()
    ys = list(range(len(conditions)))[::-1]
    for y, c in zip(ys, conditions):
        f, h = c["frame_only"], c["hierarchical"]
        ax.plot([f["ci_low"], f["ci_high"]], [y, y], color="tab:gray", linewidth=1, label="frame-only" if y == ys[0] else None)
        if h is not None:
            ax.plot([h["ci_low"], h["ci_high"]], [y, y], color="tab:blue", linewidth=4, alpha=0.6, label="seeds + frames" if y == ys[0] else None)
        ax.plot([f["difference"]], [y], "o", color="black")
    ax.axvline(0.0, color="tab:red", linewidth=0.8)
    ax.set_yticks(ys, [f"{c['condition']}\n({len(c['treatment_seeds'])} / {len(c['control_seeds'])} seeds)" for c in conditions], fontsize=7)
    ax.set_xlabel("Δ MODA (points), 95 % intervals")
    ax.set_title(title, fontsize=9)
    ax.grid(axis="x", alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path, dpi=120)
