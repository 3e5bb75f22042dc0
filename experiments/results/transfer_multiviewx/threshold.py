"""The decoder's score threshold chosen on the synthetic held-out scene and applied to the
realistic frames: ``python experiments/results/transfer_multiviewx/threshold.py``.

Inputs, committed: ``jobs/<model>_thr02_<folder>/`` and, with ``norm_stats=frame``,
``jobs/<model>_frame_thr02_<folder>/``: ``pvhdet test ... decode={threshold: 0.2}`` of the
larger-input baselines (208 x 368 seeds 1 and 2, 272 x 480 seed 0) on scene 7 (``rig_007``) and
both realistic folders, i.e. every heatmap peak scoring above 0.2 with its score
(``detections.csv``), and the ground truth and frame list of that test (``gt.txt``,
``frames.txt``). Non-maximum suppression does not depend on the threshold, so keeping the peaks
above ``t`` (``decode_bev``'s rule) is the test at threshold ``t`` (at 0.4 it reproduces every
frame's counts of the committed tests; the scores' 4 decimals decide ties).

The rule, fixed before the realistic folders were scored: per statistics (running, frame), the
threshold of THRESHOLDS with the highest MODA on scene 7, averaged over the three models. Each
model at that threshold is compared with itself at the checkpoints' 0.4, per model by the paired
frame bootstrap and over the models by the hierarchical bootstrap paired by model (2000
resamples; a realistic folder is one block, so there only the models). Models trained after the
choice (``LATER``) get the chosen threshold as it stands: each against itself at 0.4 (paired
frame bootstrap), with its own curve. Writes ``threshold.json``
(every threshold's MODA per model and folder, the choice, the differences) and prints a table.
"""

import csv
import json
from pathlib import Path

import numpy as np

from pvhdet.metrics.moda import MODA
from pvhdet.metrics.result_files import read_frames, read_reference
from pvhdet.metrics.statistics import hierarchical_difference, paired_difference

R = Path(__file__).resolve().parent
J = R / "jobs"
MODELS = ["base208_s1", "base208_s2", "base272"]  # the rule is chosen on these
LATER = [
    "sc16_s1",
    "sc16_s2",
    "sc32_s1",
    "sc32_s2",
    "sc64_s1",
    "sc64_s2",
    "sc32x25_s1",
    "sc32x25_s2",
]  # models trained after the choice: tested at it, the rule unchanged
FOLDERS = {"synthetic_heldout": "rig_007", "multiviewx_houyz_dev": "multiviewx_houyz_dev", "multiviewx_zichengduan": "multiviewx_zichengduan"}
THRESHOLDS = [round(0.2 + 0.05 * i, 2) for i in range(11)]  # 0.20 ... 0.70
CHECKPOINT_THRESHOLD = 0.4
CELL, MATCH_M = 0.025, 0.5  # grid units of the files (metres), MODA match distance


def frame_rows(test: Path, threshold: float) -> np.ndarray:
    """F x 7 per-frame rows (``per_frame.csv``'s columns) of ``test``'s peaks scoring above ``threshold``."""
    kept: dict[int, list[tuple[float, float]]] = {}
    with open(test / "detections.csv", newline="") as f:
        for r in csv.DictReader(f):
            if float(r["score"]) > threshold:
                kept.setdefault(int(r["frame"]), []).append((float(r["grid_x"]), float(r["grid_y"])))
    gts, frames = read_reference(test / "gt.txt"), read_frames(test / "frames.txt")
    metric = MODA(threshold_m=MATCH_M / CELL)
    empty = np.zeros((0, 2))
    metric.update([np.array(kept.get(i, empty)).reshape(-1, 2) for i in frames], [gts.get(i, empty) for i in frames], frame_ids=frames)
    return metric.frame_rows()


def moda(rows: np.ndarray) -> float:
    """MODA (percent) of per-frame rows, the counts summed over the frames."""
    fp, fn, n_gt = rows[:, 2:5].sum(0)
    return 100.0 * (1.0 - (fp + fn) / n_gt)


def main() -> None:
    result: dict = {"method": __doc__.split("\n\n", 2)[2].strip(), "thresholds": THRESHOLDS, "models": MODELS}
    for stats, tag in (("running", ""), ("frame", "_frame")):
        if not all((J / f"{m}{tag}_thr02_{f}" / "detections.csv").exists() for m in MODELS for f in FOLDERS):
            print(f"{stats} statistics: not all threshold-0.2 tests are here, skipped")
            continue
        later = [m for m in LATER if all((J / f"{m}{tag}_thr02_{f}" / "detections.csv").exists() for f in FOLDERS)]
        rows = {(m, f, t): frame_rows(J / f"{m}{tag}_thr02_{f}", t) for m in MODELS + later for f in FOLDERS for t in THRESHOLDS}
        curves = {f: {m: {str(t): moda(rows[m, f, t]) for t in THRESHOLDS} for m in MODELS} for f in FOLDERS}
        chosen = max(THRESHOLDS, key=lambda t: np.mean([curves["synthetic_heldout"][m][str(t)] for m in MODELS]))
        out: dict = {"chosen_on_synthetic_heldout": chosen, "moda": curves}
        for f in FOLDERS:
            mine = {m: rows[m, f, chosen] for m in MODELS}
            own = {m: rows[m, f, CHECKPOINT_THRESHOLD] for m in MODELS}
            out[f] = {
                "per_model": {m: paired_difference([mine[m]], [own[m]]) for m in MODELS},
                "over_models": hierarchical_difference(mine, own),
            }
        out["later_models"] = {
            m: {
                f: {
                    "moda": {str(t): moda(rows[m, f, t]) for t in THRESHOLDS},
                    "minus_checkpoint_threshold": paired_difference([rows[m, f, chosen]], [rows[m, f, CHECKPOINT_THRESHOLD]]),
                }
                for f in FOLDERS
            }
            for m in later
        }
        result[stats] = out
        print(f"{stats} statistics: threshold {chosen} (chosen on scene 7) minus {CHECKPOINT_THRESHOLD}")
        for f in FOLDERS:
            per = " / ".join(f"{curves[f][m][str(CHECKPOINT_THRESHOLD)]:.1f} -> {curves[f][m][str(chosen)]:.1f}" for m in MODELS)
            o = out[f]["over_models"]
            print(f"  {f:<24} {per}   over models {o['difference']:+.1f} [{o['ci_low']:+.1f}, {o['ci_high']:+.1f}]")
        for m, e in out["later_models"].items():
            for f in FOLDERS:
                c, d = e[f]["moda"], e[f]["minus_checkpoint_threshold"]
                print(
                    f"  later {m} {f:<24} {c[str(CHECKPOINT_THRESHOLD)]:.1f} -> {c[str(chosen)]:.1f} ({d['difference']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}])"
                )
    (R / "threshold.json").write_text(json.dumps(result, indent=1) + "\n")


if __name__ == "__main__":
    main()
