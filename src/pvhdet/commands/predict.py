"""``pvhdet predict ckpt_path=<file>``: detections of a checkpoint on every frame of ``data.root``."""

from __future__ import annotations

import logging
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.commands.build import build_trainer, load_module, output_dir
from pvhdet.data.datamodule import MultiviewDataModule
from pvhdet.data.detections import write_detections
from pvhdet.lit.module import DetectorLitModule
from pvhdet.metrics import write_frames, write_reference

log = logging.getLogger(__name__)


def predict_frames(cfg: DictConfig) -> tuple[DetectorLitModule, MultiviewDataModule, list[dict]]:
    """The checkpoint's module, its data and, per frame of ``data.root`` in frame order,
    ``{"frame", "xy" N x 2 metres, "score" N, "gt" M x 2 metres}``."""
    module, dm, _ = load_module(cfg)
    batches = build_trainer(cfg).predict(module, datamodule=dm)
    return module, dm, sorted((r for batch in batches for r in batch), key=lambda r: r["frame"])


def main(cfg: DictConfig) -> dict[str, float]:
    """Detections for every frame of ``data.root`` (no split) -> detections.json, detections.csv,
    frame_rate.txt (when the layout knows it) and the reference-format test.txt, gt.txt and frames.txt, so ``pvhdet evaluate`` scores them."""
    module, dm, rows = predict_frames(cfg)
    out = Path(cfg.out) if cfg.get("out") else output_dir(cfg)
    out.mkdir(parents=True, exist_ok=True)
    frames = [r["frame"] for r in rows]
    grid = module.position_grid
    xys, scores = [r["xy"].double().numpy() for r in rows], [r["score"].numpy() for r in rows]
    count = write_detections(out, frames, xys, scores, grid, frame_rate=dm.layout.frame_rate)
    write_reference(out / "test.txt", frames, [r["xy"].double().numpy() for r in rows], grid)
    write_reference(out / "gt.txt", frames, [r["gt"].double().numpy() for r in rows], grid)
    write_frames(out / "frames.txt", frames)
    log.info("%d detections in %d frames written to %s", count, len(rows), out)
    return {"frames": float(len(rows)), "detections": float(count)}
