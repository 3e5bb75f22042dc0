"""``pvhdet test ckpt_path=<file>``: test a checkpoint on the test split (``data.split=all``: every
frame of ``data.root``), writing metrics.json, per_frame.csv, test.txt, gt.txt and frames.txt; and
``pvhdet validate`` (:func:`evaluate_split` with ``stage="validate"``).

``condition={<name>:<value>}`` tests a sweep job's checkpoint under a condition the sweep did not
train (other data, e.g. ``condition={domain:multiviewx_houyz_dev}``) and also writes ``job.json``
(:func:`pvhdet.commands.jobs.condition_record`), so that ``pvhdet collect`` reads the folder as
one more job of the sweep, on one more axis.
"""

from __future__ import annotations

import time
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.commands.build import build_trainer, load_module, machine_of, output_dir, read_metrics, resolve_ckpt
from pvhdet.commands.jobs import condition_record, job_record, parse_condition, trained_job, write_job


def evaluate_split(cfg: DictConfig, stage: str) -> dict[str, float]:
    """``validate`` or ``test`` a checkpoint on the configured data."""
    module, dm, ckpt = load_module(cfg)
    trainer = build_trainer(cfg)
    run = trainer.validate if stage == "validate" else trainer.test
    results = run(module, datamodule=dm, ckpt_path=ckpt)  # the trainer records which file it tested
    return read_metrics(output_dir(cfg)) if stage == "test" else dict(results[0]) if results else {}


def main(cfg: DictConfig) -> dict[str, float]:
    if not cfg.get("condition"):
        return evaluate_split(cfg, "test")
    ckpt = Path(resolve_ckpt(cfg, required=True))
    trained = trained_job(ckpt)  # checked before the test runs, like the condition's name
    record = condition_record(trained, parse_condition(cfg.condition), job_record(cfg), f"{ckpt.parent.parent.name}/{ckpt.parent.name}/{ckpt.name}")
    start = time.perf_counter()
    metrics = evaluate_split(cfg, "test")
    write_job(output_dir(cfg), record, time.perf_counter() - start, False, machine_of(cfg))
    return metrics
