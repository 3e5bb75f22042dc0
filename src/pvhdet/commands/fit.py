"""``pvhdet fit``: train (resuming ``ckpt_path``), then test the best checkpoint by validation
MODA, or the last one when there is no validation split; returns the test metrics."""

from __future__ import annotations

import logging

import lightning as L
from omegaconf import DictConfig

from pvhdet.commands.build import build_datamodule, build_module, build_trainer, output_dir, read_metrics, resolve_ckpt

log = logging.getLogger(__name__)


def main(cfg: DictConfig) -> dict[str, float]:
    """Train (resuming ``ckpt_path``), then test the best checkpoint; returns the test metrics."""
    L.seed_everything(cfg.seed, workers=True)
    dm = build_datamodule(cfg)
    ckpt = resolve_ckpt(cfg, required=False)
    module = build_module(cfg, dm)
    trainer = build_trainer(cfg, validation=dm.has_validation)
    trainer.fit(module, datamodule=dm, ckpt_path=ckpt)
    if not cfg.get("test_after_fit", True) or trainer.fast_dev_run:
        return {}
    best = trainer.checkpoint_callback.best_model_path if dm.has_validation and trainer.checkpoint_callback else ""
    last = next((cb.best_model_path for cb in trainer.checkpoint_callbacks if getattr(cb, "filename", None) == "last"), "")
    if best:
        log.info("testing the best checkpoint by val/moda: %s", best)
    else:
        why = "no validation split" if not dm.has_validation else "no best checkpoint was saved"
        log.info("testing the last checkpoint (%s): %s", why, last or "the weights in memory")
    trainer.test(module, datamodule=dm, ckpt_path=best or last or None)
    return read_metrics(output_dir(cfg))
