"""``pvhdet validate ckpt_path=<file>``: the validation losses and MODA of a checkpoint."""

from __future__ import annotations

from omegaconf import DictConfig

from pvhdet.commands.test import evaluate_split


def main(cfg: DictConfig) -> dict[str, float]:
    return evaluate_split(cfg, "validate")
