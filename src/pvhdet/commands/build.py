"""How a command turns its composed config into parts: the DataModule (its data prepared), the
LightningModule, the Trainer, checkpoints to resume or evaluate, and a checkpoint fixed to a rig.

Checkpoint paths: ``ckpt_path=last`` resumes the newest of the run folder's ``checkpoints/last.ckpt``
and ``last-step.ckpt`` (give ``hydra.run.dir`` of the interrupted run), any other value is a file.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import asdict
from pathlib import Path

import hydra
import lightning as L
import numpy as np
import torch
from hydra.errors import InstantiationException
from omegaconf import DictConfig, OmegaConf

from pvhdet.data.augment import identity_transform
from pvhdet.data.datamodule import MultiviewDataModule
from pvhdet.data.dataset import network_view, stack_views
from pvhdet.errors import CheckpointError, ConfigError, PvhdetError, one_line
from pvhdet.geometry import Camera, VoxelGrid
from pvhdet.hardware import AUTO, choose_precision, describe, device_of, log_choice
from pvhdet.lit.module import DetectorLitModule
from pvhdet.models import MultiviewDetector
from pvhdet.models.builder import DETECTOR_OPTIONS
from pvhdet.models.decode import DECODE_DEFAULTS
from pvhdet.models.fixed_rig import FixedRigDetector
from pvhdet.models.frame_norm import wants_frame_statistics

log = logging.getLogger(__name__)


def output_dir(cfg: DictConfig) -> Path:
    return Path(cfg.paths.output_dir)


def local_rank() -> int:
    """This process's rank on its node, known before any process group exists: ``LOCAL_RANK``
    (Lightning's launcher, torchrun) or ``SLURM_LOCALID`` (srun); 0 for a single process."""
    for key in ("LOCAL_RANK", "SLURM_LOCALID"):
        if key in os.environ:
            return int(os.environ[key])
    return 0


def build_datamodule(cfg: DictConfig) -> MultiviewDataModule:
    """The DataModule of ``cfg.data``, its data rendered and indexed, every folder (errors raised before training).

    Data is prepared with Lightning's ``prepare_data`` semantics: the first process of each node
    renders synthetic data, the others wait for it and only read."""
    try:
        dm: MultiviewDataModule = hydra.utils.instantiate(OmegaConf.to_container(cfg.data, resolve=True), _convert_="all")
    except InstantiationException as exc:  # a bad option the DataModule (or its data source) names: one line, not Hydra's wrapper
        if isinstance(exc.__cause__, PvhdetError):
            raise exc.__cause__ from None
        raise
    if local_rank() == 0:
        dm.prepare_data()
    else:
        dm.wait_for_data()
    dm.indexes()
    return dm


def build_module(cfg: DictConfig, dm: MultiviewDataModule) -> DetectorLitModule:
    """The LightningModule for ``cfg`` on the grids of ``dm``; ``dm`` then serves what the built
    model needs (see :meth:`MultiviewDataModule.serve`)."""
    model = OmegaConf.to_container(cfg.model, resolve=True)
    net = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in ("encoder", "lifter", "occupancy", "fusion", "decoder")}
    net.update({k: model.pop(k) for k in DETECTOR_OPTIONS})
    data = {k: v for k, v in OmegaConf.to_container(cfg.data, resolve=True).items() if k != "_target_"}
    grid = VoxelGrid(dm.bev_grid, tuple(cfg.grid.z_range), cfg.grid.nz)  # the data's BEV grid, the grid config's levels
    module = DetectorLitModule(net=net, grid=grid.fields(), position_grid=asdict(dm.position_grid), data=data, **model)
    dm.serve(module.net)
    return module


def monitors_validation(callback: DictConfig) -> bool:
    """Whether a callback config watches a validation metric (``monitor: val/...``)."""
    return str(callback.get("monitor") or "").startswith("val/")


def build_trainer(cfg: DictConfig, validation: bool = True) -> L.Trainer:
    """The Trainer of ``cfg.trainer`` with the configured callbacks and loggers, in the precision
    :func:`pvhdet.hardware.choose_precision` picks for ``trainer.precision`` (``auto``: bf16-mixed
    where the hardware has native bf16, else 32-true; logged). Without a
    validation split (``validation=False``) the callbacks that monitor a validation metric (the
    best-``val/moda`` checkpoint) are left out: ``last.ckpt`` is then the run's result."""
    if cfg.trainer.get("accelerator") == "gpu" and not torch.cuda.is_available():
        raise ConfigError("trainer=gpu but no CUDA device is available; use trainer=cpu")
    configs = {name: c for name, c in (cfg.get("callbacks") or {}).items() if c is not None}
    if not validation:
        dropped = [name for name, c in configs.items() if monitors_validation(c)]
        if dropped:
            log.info("no validation split (data.val_fraction=0): callbacks %s are not used; the last checkpoint is tested", dropped)
        configs = {name: c for name, c in configs.items() if name not in dropped}
    callbacks = [hydra.utils.instantiate(c) for c in configs.values()]
    loggers = [hydra.utils.instantiate(c) for c in (cfg.get("logger") or {}).values() if c is not None]
    choice = choose_precision(cfg.trainer.get("precision", AUTO), cfg.trainer.get("accelerator", AUTO))
    log_choice(choice)
    return hydra.utils.instantiate(cfg.trainer, callbacks=callbacks, logger=loggers or False, precision=choice.precision)


def resolve_ckpt(cfg: DictConfig, required: bool) -> str | None:
    """``ckpt_path`` as a file path. ``last`` means the newest of this run folder's
    ``checkpoints/last.ckpt`` (end of epoch) and ``checkpoints/last-step.ckpt`` (every N steps)."""
    ckpt = cfg.get("ckpt_path")
    if ckpt is None:
        if required:
            raise ConfigError(f"`pvhdet {cfg.task_name}` needs ckpt_path=<file.ckpt>")
        return None
    if ckpt == "last":
        folder = output_dir(cfg) / "checkpoints"
        candidates = [p for p in (folder / "last.ckpt", folder / "last-step.ckpt") if p.is_file()]
        if not candidates:
            raise ConfigError(f"ckpt_path=last: no last.ckpt or last-step.ckpt in {folder} (give hydra.run.dir=<the run to resume>)")
        return str(max(candidates, key=lambda p: p.stat().st_mtime))
    if not Path(ckpt).is_file():
        raise ConfigError(f"checkpoint not found: {ckpt}")
    return str(ckpt)


def machine_of(cfg: DictConfig) -> dict:
    """The machine a run of ``cfg`` ran on (:func:`pvhdet.hardware.describe` of its trainer's device), for ``job.json``."""
    return describe(device_of(cfg.trainer.get("accelerator", AUTO)))


def read_metrics(out: Path) -> dict:
    """A run folder's ``metrics.json`` (scores, counts, and ``run``: precision and machine); {} if absent."""
    path = out / "metrics.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def load_checkpoint(path: str | Path) -> DetectorLitModule:
    """A DetectorLitModule from ``path``; CheckpointError (naming the file) when it is corrupt or foreign.

    Corrupt bytes can make torch's (weights-only) unpickler and zip reader raise nearly anything
    (UnpicklingError, IndexError, AssertionError, RuntimeError, ...; the hostile-input suite found
    these), so every exception raised while reading the file is reported as the file's problem,
    with the original class and message."""
    try:
        return DetectorLitModule.load_from_checkpoint(path, map_location="cpu")
    except PvhdetError:
        raise
    except Exception as exc:
        raise CheckpointError(path, f"not a readable pvhdet checkpoint ({exc.__class__.__name__}: {one_line(str(exc))[:300]})") from None


def apply_norm_stats(net: MultiviewDetector, norm_stats: str) -> None:
    """An inference command's ``norm_stats``: ``running`` (the BatchNorm statistics of training)
    or ``frame`` (the encoder's BatchNorms normalise each frame by its own views' statistics:
    :meth:`pvhdet.models.MultiviewDetector.use_frame_statistics`); a ConfigError otherwise."""
    net.use_frame_statistics(wants_frame_statistics(norm_stats))


DECODE_KEYS = tuple(DECODE_DEFAULTS)  # decode_bev's options: k, threshold, nms_kernel


def apply_decode(module: DetectorLitModule, cfg: DictConfig) -> None:
    """An inference command's ``decode`` (e.g. ``decode={threshold: 0.3}``) over the checkpoint's
    own decoding options, which are kept where it is null; a ConfigError for an unknown key or a
    value out of range. The checkpoint's options, not ``model.decode`` (a training setting, read
    when a model is built), decide otherwise: a ``model.decode`` unlike them is warned about."""
    raw = cfg.get("decode")
    overrides = OmegaConf.to_container(raw) if OmegaConf.is_config(raw) else {} if raw is None else raw
    if not isinstance(overrides, dict) or set(overrides) - set(DECODE_KEYS):
        raise ConfigError(f"decode must be a mapping with keys among {list(DECODE_KEYS)}, e.g. decode={{threshold: 0.3}}; got {overrides!r}")
    if not 0.0 <= overrides.get("threshold", 0.5) <= 1.0 or overrides.get("k", 1) < 1 or overrides.get("nms_kernel", 1) % 2 != 1:
        raise ConfigError(f"decode needs 0 <= threshold <= 1, k >= 1 and an odd nms_kernel; got {overrides!r}")
    requested = OmegaConf.to_container(cfg.model.decode) if cfg.get("model") and cfg.model.get("decode") else {}
    if any(module.decode_cfg.get(key) != value for key, value in requested.items()):
        log.warning(
            "model.decode %s is a training setting: this checkpoint decodes with %s (set decode={...} to change that)", requested, module.decode_cfg
        )
    module.decode_cfg = {**module.decode_cfg, **overrides}
    if overrides:
        log.info("decoding with %s (the checkpoint's, overridden by decode=%s)", module.decode_cfg, overrides)


def ensemble_files(cfg: DictConfig) -> list[str]:
    """``cfg.ensemble`` (null, one checkpoint file or a list of them) as a list of existing files;
    a ConfigError naming the first that is not a file."""
    raw = cfg.get("ensemble")
    files = [] if raw is None else [raw] if isinstance(raw, str) else list(raw)
    for file in files:
        if not isinstance(file, str) or not Path(file).is_file():
            raise ConfigError(f"ensemble: checkpoint not found: {file}")
    return [str(f) for f in files]


def join_ensemble(module: DetectorLitModule, ckpt: str, files: list[str]) -> None:
    """``module`` (loaded from ``ckpt``) joined by the checkpoints ``files`` into one detector
    (:meth:`DetectorLitModule.join`); a ConfigError naming the file whose BEV grid, input size or
    served inputs (silhouettes, strides) differ from ``ckpt``'s."""
    size = (module.hparams.data or {}).get("input_size")
    others = []
    for file in files:
        other = load_checkpoint(file)
        other_size = (other.hparams.data or {}).get("input_size")
        if other.bev_grid != module.bev_grid or other_size != size:
            raise ConfigError(
                f"ensemble: {file}: its BEV grid or input size differs from {ckpt}'s ({other.bev_grid}, {other_size} against {module.bev_grid}, {size})"
            )
        others.append(other)
    try:
        module.join(others, [ckpt, *files])
    except ValueError as exc:
        raise ConfigError(f"ensemble of {[ckpt, *files]}: {exc}") from None
    log.info("running %d checkpoints as one detector (their heatmap probabilities and offsets averaged): %s", len(files) + 1, [ckpt, *files])


def load_module(cfg: DictConfig) -> tuple[DetectorLitModule, MultiviewDataModule, str | None]:
    """The checkpoint's module (with ``cfg.ensemble``, joined by those checkpoints into one
    detector: :func:`join_ensemble`; its BatchNorm statistics set by ``cfg.norm_stats``, its
    decoding options overridden by ``cfg.decode``), a DataModule from ``cfg.data`` checked against
    its grid, and the checkpoint's path for the trainer to load (None for an ensemble, whose
    weights are loaded already)."""
    ckpt = resolve_ckpt(cfg, required=True)
    module = load_checkpoint(ckpt)
    files = ensemble_files(cfg)
    if files:
        join_ensemble(module, ckpt, files)
        ckpt = None
    apply_norm_stats(module.net, cfg.get("norm_stats", "running"))
    apply_decode(module, cfg)
    dm = build_datamodule(cfg)
    if dm.bev_grid != module.bev_grid:
        raise ConfigError(f"the data's BEV grid {dm.bev_grid} differs from the checkpoint's {module.bev_grid}")
    dm.serve(module.net)
    return module, dm, ckpt


def rig_detector(module: DetectorLitModule, cameras: list[Camera]) -> tuple[FixedRigDetector, dict[str, torch.Tensor]]:
    """The checkpoint's network fixed to ``cameras`` (a rig's, at their calibration size) at its
    training input size, in eval mode, and the view entries of a batch of that rig (``K``,
    ``cam_T_world``, ``depth_sign``, ``content``: what its plan was built from)."""
    input_size = tuple(module.hparams.data["input_size"])
    tf = identity_transform(input_size)
    views = stack_views([network_view(np.zeros((*c.image_size, 3), np.uint8), c, tf) for c in cameras])
    views.pop("images")
    detector = FixedRigDetector(module.net, views["K"], views["cam_T_world"], views["depth_sign"], views["content"], input_size)
    return detector.eval(), views
