"""``pvhdet predict ckpt_path=<file>``: detections of a checkpoint on every frame of ``data.root``."""

from __future__ import annotations

import json
import logging
from pathlib import Path

from omegaconf import DictConfig

from pvhdet.commands.build import build_trainer, load_module, output_dir
from pvhdet.metrics import write_frames, write_reference

log = logging.getLogger(__name__)


def main(cfg: DictConfig) -> dict[str, float]:
    """Detections for every frame of ``data.root`` (no split) -> detections.json, detections.csv,
    and the reference-format test.txt, gt.txt and frames.txt, so ``pvhdet evaluate`` scores them."""
    module, dm, _ = load_module(cfg)
    trainer = build_trainer(cfg)
    batches = trainer.predict(module, datamodule=dm)
    rows = sorted((r for batch in batches for r in batch), key=lambda r: r["frame"])
    out = Path(cfg.out) if cfg.get("out") else output_dir(cfg)
    out.mkdir(parents=True, exist_ok=True)
    grid = module.position_grid
    records, lines = [], ["frame,x_m,y_m,grid_x,grid_y,score"]
    for r in rows:
        xy = r["xy"].double().numpy()
        cells = grid.cell_from_world(xy) if len(xy) else xy
        dets = [
            {"x_m": float(p[0]), "y_m": float(p[1]), "grid_x": float(c[0]), "grid_y": float(c[1]), "score": float(s)}
            for p, c, s in zip(xy, cells, r["score"].tolist())
        ]
        records.append({"frame": r["frame"], "detections": dets})
        lines += [f"{r['frame']},{d['x_m']:.4f},{d['y_m']:.4f},{d['grid_x']:.2f},{d['grid_y']:.2f},{d['score']:.4f}" for d in dets]
    (out / "detections.json").write_text(json.dumps(records, indent=1))
    (out / "detections.csv").write_text("\n".join(lines) + "\n")
    frames = [r["frame"] for r in rows]
    write_reference(out / "test.txt", frames, [r["xy"].double().numpy() for r in rows], grid)
    write_reference(out / "gt.txt", frames, [r["gt"].double().numpy() for r in rows], grid)
    write_frames(out / "frames.txt", frames)
    log.info("detections for %d frames written to %s", len(rows), out)
    return {"frames": float(len(rows)), "detections": float(len(lines) - 1)}
