"""``pvhdet test ckpt_path=<file>``: test a checkpoint on the test split (``data.split=all``: every
frame of ``data.root``), writing metrics.json, test.txt, gt.txt and frames.txt; and
``pvhdet validate`` (:func:`evaluate_split` with ``stage="validate"``)."""

from __future__ import annotations

from omegaconf import DictConfig

from pvhdet.commands.build import build_trainer, load_module, output_dir, read_metrics


def evaluate_split(cfg: DictConfig, stage: str) -> dict[str, float]:
    """``validate`` or ``test`` a checkpoint on the configured data."""
    module, dm, ckpt = load_module(cfg)
    trainer = build_trainer(cfg)
    run = trainer.validate if stage == "validate" else trainer.test
    results = run(module, datamodule=dm, ckpt_path=ckpt)  # the trainer records which file it tested
    return read_metrics(output_dir(cfg)) if stage == "test" else dict(results[0]) if results else {}


def main(cfg: DictConfig) -> dict[str, float]:
    return evaluate_split(cfg, "test")
