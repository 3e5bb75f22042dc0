"""The transfer recipes at 208 x 368 in one picture, from the committed job files alone:
``python experiments/results/transfer_multiviewx/figure.py`` writes ``recipes.png`` beside it.

Two panels, the held-out synthetic scene 7 and ``multiviewx_houyz_dev`` (realistic frames, test
only), MODA per recipe: one filled dot per seed at the checkpoint's threshold 0.4
(``jobs/<job>_<folder>/metrics.json``), a hollow one at the threshold 0.45 that ``threshold.py``
chose on scene 7 (from ``threshold.json``, or an ensemble's ``jobs/<ensemble>_thr045_*`` test), a
bar at the mean of the filled dots. Recipes whose jobs are not all there are left out.
"""

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

R = Path(__file__).resolve().parent
J = R / "jobs"
PANELS = {
    "synthetic_heldout": "synthetic held-out scene 7 (50 frames)",
    "multiviewx_houyz_dev": "multiviewx_houyz_dev (10 realistic frames, test only)",
}
RECIPES = {
    "8 x 50": ("base208", "base208_s1", "base208_s2"),
    "16 x 25": ("sc16_s1", "sc16_s2"),
    "32 x 12": ("sc32_s1", "sc32_s2", "sc32_s3", "sc32_s4"),
    "64 x 6": ("sc64_s1", "sc64_s2"),
    "32 x 25": ("sc32x25_s1", "sc32x25_s2"),
    "2-stage\nM&C": ("pvhL32_s1", "pvhL32_s2"),
    "2-stage\nConcat": ("pvhC32_s1", "pvhC32_s2"),
    "2-stage M&C\nmasks 0.1": ("pvhL32t_s1", "pvhL32t_s2"),
    "2-stage M&C\nU-Net masks": ("pvhS32_s1", "pvhS32_s2", "pvhS32_s3", "pvhS32_s4"),
    "ensemble\n32 x 12 pair": ("ens_sc32",),
    "ensemble\n32 x 25 pair": ("ens_sc32x25",),
    "ensemble\nall four": ("ens_sc32_four",),
    "ensemble\nsix": ("ens_sc32_six",),
}  # label -> the jobs (seeds, or one ensemble) of that recipe; every one a 208 x 368 model
GOAL = 80.0  # issue 23's goal on multiviewx_houyz_dev, no oracle input


def moda(job: str, folder: str) -> float | None:
    """MODA of ``job``'s test on ``folder``, None where it was not run."""
    path = J / f"{job}_{folder}" / "metrics.json"
    return json.loads(path.read_text())["moda"] if path.exists() else None


def at_chosen_threshold(job: str, folder: str, curves: dict) -> float | None:
    """MODA of ``job`` on ``folder`` at the threshold chosen on scene 7: its threshold.py curve
    (running statistics), or its own test at 0.45 (an ensemble); None where neither exists."""
    chosen = str(curves["chosen_on_synthetic_heldout"])
    later = curves["later_models"].get(job)
    if later is not None:
        return later[folder]["moda"][chosen]
    if job in curves["moda"][folder]:
        return curves["moda"][folder][job][chosen]
    return moda(f"{job}_thr045", folder)


def main() -> None:
    curves = json.loads((R / "threshold.json").read_text())["running"]
    shown = {label: jobs for label, jobs in RECIPES.items() if all(moda(j, f) is not None for j in jobs for f in PANELS)}
    fig, axes = plt.subplots(1, len(PANELS), figsize=(max(8.4, 0.8 * len(shown)) * len(PANELS), 4.6), sharey=True)
    for ax, (folder, title) in zip(axes, PANELS.items()):
        for x, jobs in enumerate(shown.values()):
            plain = [moda(j, folder) for j in jobs]
            chosen = [at_chosen_threshold(j, folder, curves) for j in jobs]
            ax.bar(x, sum(plain) / len(plain), width=0.6, color="#c9d6e8", edgecolor="#4a6a94")
            offsets = [0.12 * (i - (len(plain) - 1) / 2) for i in range(len(plain))]
            ax.scatter([x + o for o in offsets], plain, color="#1f3b63", zorder=3, s=22)
            hollow = [(x + o, v) for o, v in zip(offsets, chosen) if v is not None]
            ax.scatter([u for u, _ in hollow], [v for _, v in hollow], facecolors="none", edgecolors="#b5471b", zorder=3, s=30)
        if folder == "multiviewx_houyz_dev":
            ax.axhline(GOAL, color="#b5471b", linestyle="--", linewidth=1)
            ax.text(len(shown) - 0.5, GOAL + 0.5, "goal 80", color="#b5471b", ha="right", va="bottom", fontsize=8)
        ax.set_xticks(range(len(shown)), list(shown), fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.set_ylim(50, 90)
        ax.grid(axis="y", linewidth=0.3)
    axes[0].set_ylabel("MODA (%)")
    fig.suptitle(
        "208 x 368 models, baselines unless named, by training scenes x frames; 2-stage: PVH on 32 x 12, learned masks (bar: mean; dots: seeds at threshold 0.4; hollow: at 0.45, chosen on scene 7)",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(R / "recipes.png", dpi=130)
    print(f"wrote {R / 'recipes.png'}: {', '.join(label.replace(chr(10), ' ') for label in shown)}")


if __name__ == "__main__":
    main()
