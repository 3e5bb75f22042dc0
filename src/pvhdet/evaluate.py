"""``pvhdet evaluate``: score reference-format ``frame x y`` files the way the papers do."""

from __future__ import annotations

import json
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.metrics import evaluate_files


def main(cfg: DictConfig) -> dict[str, float]:
    scores = evaluate_files(cfg.pred, cfg.gt, cell=cfg.cell, threshold_m=cfg.threshold_m, mvdet_compat=cfg.mvdet_compat)
    print("  ".join(f"{k.upper() if k in ('moda', 'modp') else k.capitalize()} {scores[k]:.1f}" for k in ("moda", "modp", "precision", "recall")))
    if cfg.get("json"):
        Path(cfg.json).write_text(json.dumps({k: scores[k] for k in ("moda", "modp", "precision", "recall")}, indent=2))
    return scores
