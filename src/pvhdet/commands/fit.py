"""``pvhdet fit``: train (resuming ``ckpt_path``), then test the best checkpoint by validation
MODA, or the last one when there is no validation split; returns the test metrics.

In a multirun (a sweep) each job folder is resumable, so a sweep rerun into the same folder
(``hydra.sweep.dir=<it>``) finishes what is left: a job whose folder holds its result files
(``job.json``, ``metrics.json``, ``per_frame.csv``; :mod:`pvhdet.commands.jobs`) recorded with
the config it would run now is done and skipped (another config there is an error); one with
checkpoints continues from its newest last checkpoint (training is deterministic, so it ends as
an uninterrupted run would); the others start. A job another process is running (a lock in its
folder) is skipped too, so two processes, or machines with a shared folder, can run one sweep
together; a folder of result files copied from elsewhere (a repository, another machine) is
finished the same way. A finished job writes ``job.json`` last.
"""

from __future__ import annotations

import logging
import time

import lightning as L
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig, open_dict

from pvhdet.atomic import exclusive_lock
from pvhdet.commands.build import build_datamodule, build_module, build_trainer, machine_of, output_dir, read_metrics, resolve_ckpt
from pvhdet.commands.jobs import RESULT_FILES, finished, job_record, write_job
from pvhdet.errors import ConfigError

log = logging.getLogger(__name__)


def main(cfg: DictConfig) -> dict[str, float]:
    if not HydraConfig.initialized() or HydraConfig.get().mode != RunMode.MULTIRUN:
        return train_and_test(cfg)
    out = output_dir(cfg)
    record = job_record(cfg)
    with exclusive_lock(out / ".job.lock", wait=False) as mine:
        if not mine:
            log.info("%s: another process is running this job: skipped", out)
            return {}
        if finished(out, record):
            log.info("%s: finished before (%s match its config): skipped", out, ", ".join(RESULT_FILES))
            return read_metrics(out)
        resumed = cfg.get("ckpt_path") is None and any((out / "checkpoints").glob("last*.ckpt"))
        if resumed:
            log.info("%s: resuming the interrupted job from its last checkpoint", out)
            with open_dict(cfg):
                cfg.ckpt_path = "last"
        start = time.perf_counter()
        metrics = train_and_test(cfg)
        write_job(out, record, time.perf_counter() - start, resumed, machine_of(cfg))
        return metrics


def train_and_test(cfg: DictConfig) -> dict[str, float]:
    """Train (resuming ``ckpt_path``), then test the best checkpoint; returns the test metrics."""
    if cfg.get("ensemble"):
        raise ConfigError("ensemble: fit trains one model; test several checkpoints as one with `pvhdet test ckpt_path=<a> ensemble=[<b>, ...]`")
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
