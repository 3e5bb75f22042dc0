"""``pvhdet evaluate``: score reference-format ``frame x y`` files the way the papers do."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.metrics import evaluate_files


def main(cfg: DictConfig) -> dict[str, float]:
    scores = evaluate_files(cfg.pred, cfg.gt, cfg.get("frames"), cell=cfg.cell, threshold_m=cfg.threshold_m, compat=cfg.get("compat"))
    print("  ".join(f"{k.upper() if k in ('moda', 'modp') else k.capitalize()} {scores[k]:.1f}" for k in ("moda", "modp", "precision", "recall")))
    n = scores["pred_frames_without_gt"]
    rule = "their predictions are false positives" if cfg.get("compat") is None else f"scored by the {cfg.compat} evaluator's rules"
    print(f"{n} prediction frame(s) have no ground-truth line ({rule}); {scores['frames']} frames evaluated")
    if cfg.get("json"):
        Path(cfg.json).write_text(json.dumps(scores, indent=2))
    return scores
