"""The randomization ablation of README "Pixels it has never seen", recomputed from the committed
job files alone: ``python experiments/results/transfer_multiviewx/ablation.py`` reads
``jobs/abl_no_<group>_<frames>/`` (the baseline retrained with one ``randomize`` group off, seed 0),
``jobs/base*_<frames>/`` (the full recipe's baseline, seeds 0-2) and ``jobs/abl_no_<group>_mask_iou.json``,
writes the key ``randomization_ablation`` of ``results.json`` and prints one row per group:
MODA (precision / recall) on each test, its paired frame-bootstrap difference from the seed-0
baseline (2000 resamples), and whether it lies outside the baseline's three seeds."""

import json
from pathlib import Path

from pvhdet.frame_ids import FOLDER_STRIDE
from pvhdet.metrics.statistics import mean_std, paired_difference, read_per_frame

R = Path(__file__).resolve().parent
J = R / "jobs"
GROUPS = ["people", "scene", "light", "camera"]
FOLDERS = ["synthetic_heldout", "multiviewx_houyz_dev", "multiviewx_zichengduan"]
KEYS = ["moda", "modp", "precision", "recall", "tp", "fp", "fn", "n_gt", "frames"]


def rows(path):
    r = read_per_frame(path)
    r[:, 0] = r[:, 0] % FOLDER_STRIDE  # scene 7 tested alone (0..49) or as folder 7 of the fit (700000..)
    return r


def metrics(path):
    m = json.loads(path.read_text())
    return {k: m[k] for k in KEYS}


out = {
    "method": "the baseline of experiment=transfer_multiviewx (fusion=none occupancy=none, seed 0) trained with one "
    "randomize group off (randomize@data.synth.randomize=no_<group>, its own 8 rendered scenes), tested on the "
    "full-randomization held-out scene 7 (the same frames as the baseline rows) and on both realistic folders (test only). "
    "minus_base: paired_difference against the seed-0 baseline (frame-only, 2000 resamples); base_seeds: the "
    "baseline's seeds 0-2 on the same frames, the seed spread a one-seed row must leave to count.",
    "base_seeds": {},
    "groups": {},
}
for f in FOLDERS:
    vals = [json.loads((J / f"{b}_{f}" / "metrics.json").read_text())["moda"] for b in ("base", "base_s1", "base_s2")]
    m, s = mean_std(vals)
    out["base_seeds"][f] = {"moda": vals, "mean": m, "std": s}
for g in GROUPS:
    entry = {}
    for f in FOLDERS + ["ablated_heldout"]:
        d = J / f"abl_no_{g}_{f}"
        if not (d / "per_frame.csv").exists():
            continue
        e = {"metrics": metrics(d / "metrics.json")}
        if f in FOLDERS:
            base = J / f"base_{f}" / "per_frame.csv"
            e["minus_base"] = paired_difference([rows(d / "per_frame.csv")], [rows(base)])
            lo, hi = min(out["base_seeds"][f]["moda"]), max(out["base_seeds"][f]["moda"])
            e["outside_base_seed_range"] = not lo <= e["metrics"]["moda"] <= hi
        entry[f] = e
    iou = J / f"abl_no_{g}_mask_iou.json"
    if iou.exists():
        entry["mask_iou"] = json.loads(iou.read_text())["learned_iou"]["0.5"]
    out["groups"][g] = entry
res = json.loads((R / "results.json").read_text())
res["randomization_ablation"] = out
(R / "results.json").write_text(json.dumps(res, indent=2) + "\n")
print("base seeds:", {f: (round(v["mean"], 1), round(v["std"], 1), v["moda"]) for f, v in out["base_seeds"].items()})
for g, e in out["groups"].items():
    cells = []
    for f in FOLDERS + ["ablated_heldout"]:
        if f not in e:
            cells.append(f"{f}: -")
            continue
        m = e[f]["metrics"]
        c = f"{f}: {m['moda']:.1f} (P {m['precision']:.1f} R {m['recall']:.1f})"
        if "minus_base" in e[f]:
            d = e[f]["minus_base"]
            c += f" d {d['difference']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]{' OUT' if e[f]['outside_base_seed_range'] else ''}"
        cells.append(c)
    print(g, "| mask", round(e.get("mask_iou", float("nan")), 3), "|", " | ".join(cells))
