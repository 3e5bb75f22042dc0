"""``pvhdet synth``: render a synthetic dataset (resumable; refuses to replace a different one).

``rig`` is a packaged rig (wildtrack, multiviewx, ring), ``random`` (a rig drawn from ``seed``)
or a rig folder (``dataset.yaml`` + ``calibrations/``, as ``pvhdet video`` reads it). Without
``out`` the dataset goes to ``<paths.data_dir>/synthetic_<rig>`` (a folder: its name; random:
``synthetic_random_<seed>``; ``_dr`` appended with any randomization). ``randomize`` (a config group: ``none`` or ``full``, then per
switch) sets the domain randomization (:class:`pvhdet.simulator.DomainRandomization`).
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from pvhdet.simulator.rigs import RIGS
from pvhdet.simulator.writer import synthesize


def default_out(data_dir: str | Path, rig: str, seed: int, randomized: bool = False) -> Path:
    """Where ``rig``'s synthetic dataset goes when ``out`` is not given (``randomized``: with ``_dr`` appended)."""
    rig = str(rig)
    name = f"random_{seed}" if rig == "random" else rig if rig in RIGS else Path(rig).expanduser().resolve().name
    return Path(data_dir) / f"synthetic_{name}{'_dr' if randomized else ''}"


def main(cfg: DictConfig) -> str:
    randomize = hydra.utils.instantiate(cfg.randomize)
    out = Path(cfg.out) if cfg.get("out") else default_out(cfg.paths.data_dir, cfg.rig, cfg.seed, randomize.any)
    out = synthesize(
        rig=str(cfg.rig),
        out=out,
        frames=cfg.frames,
        image_scale=cfg.image_scale,
        seed=cfg.seed,
        num_people=cfg.num_people,
        ring_cameras=cfg.ring_cameras,
        workers=cfg.workers,
        overwrite=cfg.overwrite,
        randomize=randomize,
    )
    print(f"synthetic {cfg.rig} dataset at {out}")
    return str(out)
