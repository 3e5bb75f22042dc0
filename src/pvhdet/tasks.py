"""What each Lightning-style subcommand does with its composed config (fit, validate, test, predict).

``build_datamodule``, ``build_module`` and ``build_trainer`` make the DataModule (rendering
synthetic data first when configured), the LightningModule and the Trainer; the verbs below run
them. Checkpoint paths: ``ckpt_path=last`` resumes the newest of the run folder's
``checkpoints/last.ckpt`` and ``last-step.ckpt`` (give ``hydra.run.dir`` of the interrupted
run), any other value is a file.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import asdict
from pathlib import Path

import hydra
import lightning as L
import torch
from omegaconf import DictConfig, OmegaConf

from pvhdet.data.datamodule import MultiviewDataModule
from pvhdet.errors import CheckpointError, ConfigError, PvhdetError, one_line
from pvhdet.lit.module import PVHLitModule
from pvhdet.metrics import write_frames, write_reference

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


def build_datamodule(cfg: DictConfig, needs_silhouettes: bool) -> MultiviewDataModule:
    """The DataModule of ``cfg.data``, its data rendered/indexed (errors raised before training).

    Data is prepared with Lightning's ``prepare_data`` semantics: the first process of each node
    renders synthetic data, the others wait for it and only read."""
    data_cfg = OmegaConf.to_container(cfg.data, resolve=True)
    if not needs_silhouettes and data_cfg.get("silhouettes"):
        log.info("occupancy=%s needs no silhouettes: not loading '%s'", cfg.occupancy._target_.rsplit(".", 1)[-1], data_cfg["silhouettes"])
        data_cfg["silhouettes"] = None
    dm: MultiviewDataModule = hydra.utils.instantiate(data_cfg, _convert_="all")
    if local_rank() == 0:
        dm.prepare_data()
    else:
        dm.wait_for_data()
    dm.load()
    return dm


def build_module(cfg: DictConfig, dm: MultiviewDataModule) -> PVHLitModule:
    """The LightningModule for ``cfg`` on the grids of ``dm``."""
    model = OmegaConf.to_container(cfg.model, resolve=True)
    net = {k: OmegaConf.to_container(cfg[k], resolve=True) for k in ("encoder", "lifter", "occupancy", "fusion", "decoder")}
    net.update(bev_channels=model.pop("bev_channels"), image_heads=model.pop("image_heads"))
    data = {k: v for k, v in OmegaConf.to_container(cfg.data, resolve=True).items() if k != "_target_"}
    return PVHLitModule(net=net, bev=asdict(dm.bev_grid), position_grid=asdict(dm.position_grid), data=data, **model)


def needs_silhouettes(cfg: DictConfig) -> bool:
    """Whether the configured model builds an occupancy volume (fusion=none ignores it)."""
    return not cfg.occupancy._target_.endswith("NoOccupancy") and not cfg.fusion._target_.endswith("NoFusion")


def monitors_validation(callback: DictConfig) -> bool:
    """Whether a callback config watches a validation metric (``monitor: val/...``)."""
    return str(callback.get("monitor") or "").startswith("val/")


def build_trainer(cfg: DictConfig, validation: bool = True) -> L.Trainer:
    """The Trainer of ``cfg.trainer`` with the configured callbacks and loggers. Without a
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
    return hydra.utils.instantiate(cfg.trainer, callbacks=callbacks, logger=loggers or False)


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


def fit(cfg: DictConfig) -> dict[str, float]:
    """Train (resuming ``ckpt_path``), then test the best checkpoint; returns the test metrics."""
    L.seed_everything(cfg.seed, workers=True)
    dm = build_datamodule(cfg, needs_silhouettes(cfg))
    ckpt = resolve_ckpt(cfg, required=False)
    module = build_module(cfg, dm)
    module.output_dir = output_dir(cfg)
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


def read_metrics(out: Path) -> dict[str, float]:
    path = out / "metrics.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def load_checkpoint(path: str | Path) -> PVHLitModule:
    """A PVHLitModule from ``path``; CheckpointError (naming the file) when it is corrupt or foreign.

    Corrupt bytes can make torch's (weights-only) unpickler and zip reader raise nearly anything
    (UnpicklingError, IndexError, AssertionError, RuntimeError, ...; the hostile-input suite found
    these), so every exception raised while reading the file is reported as the file's problem,
    with the original class and message."""
    try:
        return PVHLitModule.load_from_checkpoint(path, map_location="cpu")
    except PvhdetError:
        raise
    except Exception as exc:
        raise CheckpointError(path, f"not a readable pvhdet checkpoint ({exc.__class__.__name__}: {one_line(str(exc))[:300]})") from None


def load_module(cfg: DictConfig) -> tuple[PVHLitModule, MultiviewDataModule]:
    """The checkpoint's module and a DataModule from ``cfg.data`` checked against its grid."""
    ckpt = resolve_ckpt(cfg, required=True)
    module = load_checkpoint(ckpt)
    uses_sil = module.net.needs_silhouettes
    dm = build_datamodule(cfg, uses_sil)
    if dm.bev_grid != module.bev:
        raise ConfigError(f"the data's BEV grid {dm.bev_grid} differs from the checkpoint's {module.bev}")
    module.output_dir = output_dir(cfg)
    return module, dm


def evaluate_split(cfg: DictConfig, stage: str) -> dict[str, float]:
    """``validate`` or ``test`` a checkpoint on the configured data."""
    module, dm = load_module(cfg)
    trainer = build_trainer(cfg)
    run = trainer.validate if stage == "validate" else trainer.test
    results = run(module, datamodule=dm)
    return read_metrics(output_dir(cfg)) if stage == "test" else dict(results[0]) if results else {}


def validate(cfg: DictConfig) -> dict[str, float]:
    return evaluate_split(cfg, "validate")


def test(cfg: DictConfig) -> dict[str, float]:
    return evaluate_split(cfg, "test")


def predict(cfg: DictConfig) -> dict[str, float]:
    """Detections for every frame of ``data.root`` (no split) -> detections.json, detections.csv,
    and the reference-format test.txt, gt.txt and frames.txt, so ``pvhdet evaluate`` scores them."""
    module, dm = load_module(cfg)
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

