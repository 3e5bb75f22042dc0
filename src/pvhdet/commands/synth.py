"""``pvhdet synth``: render a synthetic dataset (resumable; refuses to replace a different one)."""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

from pvhdet.simulator.writer import synthesize


def main(cfg: DictConfig) -> str:
    out = synthesize(
        rig=cfg.rig,
        out=Path(cfg.out),
        frames=cfg.frames,
        image_scale=cfg.image_scale,
        seed=cfg.seed,
        num_people=cfg.num_people,
        ring_cameras=cfg.ring_cameras,
        workers=cfg.workers,
        overwrite=cfg.overwrite,
    )
    print(f"synthetic {cfg.rig} dataset at {out}")
    return str(out)
