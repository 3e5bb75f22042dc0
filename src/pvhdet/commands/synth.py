"""``pvhdet synth``: render a synthetic dataset (resumable; refuses to replace a different one).

``rig`` is a packaged rig (wildtrack, multiviewx, ring), ``random`` (a rig drawn from ``seed``,
around the area of the rig ``random_area`` when given) or a rig folder (``dataset.yaml`` +
``calibrations/``, as ``pvhdet video`` reads it). Without ``out`` the dataset goes to
``<paths.data_dir>/synthetic_<rig>`` (a folder: its name; random: ``synthetic_random_<seed>``,
around an area ``synthetic_random_<area>_<seed>``; ``_dr`` appended with any randomization).
``randomize`` (a config group: ``none`` or ``full``, then per switch) sets the domain
randomization (:class:`pvhdet.simulator.DomainRandomization`).
"""

from __future__ import annotations

from pathlib import Path

import hydra
from omegaconf import DictConfig

from pvhdet.simulator.rigs import RIGS
from pvhdet.simulator.writer import synthesize


def _rig_name(rig: str) -> str:
    """A packaged rig's name, or a rig folder's."""
    return rig if rig in RIGS else Path(rig).expanduser().resolve().name


def default_out(data_dir: str | Path, rig: str, seed: int, random_area: str | None = None, randomized: bool = False) -> Path:
    """Where ``rig``'s synthetic dataset goes when ``out`` is not given (``randomized``: with ``_dr`` appended)."""
    rig = str(rig)
    if rig == "random":
        name = f"random_{seed}" if random_area is None else f"random_{_rig_name(str(random_area))}_{seed}"
    else:
        name = _rig_name(rig)
    return Path(data_dir) / f"synthetic_{name}{'_dr' if randomized else ''}"


def main(cfg: DictConfig) -> str:
    randomize = hydra.utils.instantiate(cfg.randomize)
    out = Path(cfg.out) if cfg.get("out") else default_out(cfg.paths.data_dir, cfg.rig, cfg.seed, cfg.random_area, randomize.any)
    out = synthesize(
        rig=str(cfg.rig),
        out=out,
        frames=cfg.frames,
        image_scale=cfg.image_scale,
        seed=cfg.seed,
        num_people=cfg.num_people,
        ring_cameras=cfg.ring_cameras,
        random_area=cfg.random_area,
        workers=cfg.workers,
        overwrite=cfg.overwrite,
        randomize=randomize,
    )
    print(f"synthetic {cfg.rig} dataset at {out}")
    return str(out)
