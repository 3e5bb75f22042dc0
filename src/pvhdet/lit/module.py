"""LightningModule: training, evaluation and result files around :class:`MultiviewDetector`.

The detector is built from the Hydra configs of its parts (``net``), stored as hyper-parameters
so ``PVHLitModule.load_from_checkpoint(path)`` needs nothing else. Logs ``train/*`` and
``val/*`` losses and ``val/moda``, ``val/modp``, ``val/precision``, ``val/recall`` (the MODA
metric drives checkpointing). At test time it writes ``test.txt`` / ``gt.txt`` in the reference
``frame x y`` 2.5 cm-grid format and ``metrics.json`` into ``output_dir``.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path
from typing import Any

import hydra
import lightning as L
import torch
from omegaconf import DictConfig, OmegaConf

from pvhdet.errors import ConfigError
from pvhdet.geometry import WorldGrid
from pvhdet.metrics import MODA, decode_bev, write_frames, write_reference
from pvhdet.models import MultiviewDetector
from pvhdet.models.losses import DetectionLoss

log = logging.getLogger(__name__)


def build_detector(net: dict, bev: WorldGrid) -> MultiviewDetector:
    """Instantiate the detector from its parts' Hydra configs; the lifter gets the BEV grid."""
    return MultiviewDetector(
        encoder=hydra.utils.instantiate(net["encoder"]),
        lifter=hydra.utils.instantiate(net["lifter"], _partial_=True)(bev=bev),  # bev stays a WorldGrid
        occupancy=hydra.utils.instantiate(net["occupancy"]),
        fusion=hydra.utils.instantiate(net["fusion"]),
        decoder=hydra.utils.instantiate(net["decoder"]),
        bev_channels=net.get("bev_channels", 128),
        image_heads=net.get("image_heads", True),
    )


def warn_if_undefined(scores: dict[str, float], split: str) -> None:
    """Say so when the split has no ground-truth people: MODA, MODP and recall are then NaN."""
    if scores.get("n_gt", 1) == 0:
        log.warning("the %s frames have no annotated people inside the BEV grid: MODA, MODP and recall are undefined (NaN)", split)


def _grid(fields: dict) -> WorldGrid:
    """A WorldGrid from its stored fields (a checkpoint keeps ``origin`` as a list)."""
    return WorldGrid(**{**fields, "origin": tuple(fields["origin"])})


def _plain(cfg: Any) -> Any:
    return OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg


class PVHLitModule(L.LightningModule):
    """Training/evaluation logic. ``bev`` and ``position_grid`` are WorldGrid field dicts; ``data``
    (the DataModule arguments it was trained with) lets notebooks and ``predict`` rebuild inputs."""

    def __init__(
        self,
        net: dict,
        bev: dict,
        position_grid: dict,
        loss: dict | None = None,
        lr: float = 1e-3,
        weight_decay: float = 1e-4,
        pct_start: float = 0.3,
        decode: dict | None = None,
        threshold_m: float = 0.5,
        compile: bool = False,
        data: dict | None = None,
    ) -> None:
        super().__init__()
        self.save_hyperparameters({k: _plain(v) for k, v in locals().items() if k not in ("self", "__class__")})
        self.bev, self.position_grid = (_grid(self.hparams[k]) for k in ("bev", "position_grid"))
        self.net = build_detector(self.hparams.net, self.bev)
        self.criterion = DetectionLoss(**(self.hparams.loss or {}))
        self.decode_cfg = dict(self.hparams.decode or {})
        self.val_moda = MODA(threshold_m=threshold_m)
        self.test_moda = MODA(threshold_m=threshold_m)
        self.output_dir: Path | None = None  # set by the CLI; test result files go here
        self._test_rows: list[tuple[int, torch.Tensor, torch.Tensor]] = []
        self._forward = torch.compile(self.net) if compile else self.net

    # --- core -----------------------------------------------------------------------------
    def forward(self, batch: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        return self._forward(batch)

    def detections(self, outputs: dict[str, torch.Tensor], frames: torch.Tensor | None = None) -> list[dict[str, torch.Tensor]]:
        """Per-sample world-metre detections ``{"xy": N x 2, "score": N}`` of a forward's outputs.

        Non-finite heatmap cells never become detections (see ``decode_bev``); the frames that
        have any are logged as a warning, since they mean a diverged model or broken inputs."""
        center = outputs["center"].float()
        broken = ~torch.isfinite(center).flatten(1).all(1)
        if broken.any():
            which = frames[broken].tolist() if frames is not None else broken.nonzero()[:, 0].tolist()
            log.warning("frame(s) %s: the BEV heatmap has non-finite values (diverged model or broken inputs); those cells give no detections", which)
        return decode_bev(center, outputs["offset"].float(), self.bev, **self.decode_cfg)

    @staticmethod
    def ground_truth(batch: dict[str, torch.Tensor]) -> list[torch.Tensor]:
        return [xy[m] for xy, m in zip(batch["world_xy"], batch["world_mask"])]

    def _step(self, batch: dict[str, torch.Tensor], stage: str) -> tuple[dict, dict]:
        outputs = self(batch)
        losses = self.criterion(outputs, batch)
        bs = batch["images"].shape[0]
        terms = {f"{stage}/{k}": v for k, v in losses.items() if k != "loss"}
        # epoch means over every process (one all-reduce per term; a no-op in one process)
        self.log_dict(terms, on_step=stage == "train", on_epoch=True, batch_size=bs, sync_dist=True)
        self.log(f"{stage}/loss", losses["loss"], on_step=stage == "train", on_epoch=True, batch_size=bs, prog_bar=True, sync_dist=True)
        return outputs, losses

    def training_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> torch.Tensor:
        outputs, losses = self._step(batch, "train")
        if not torch.isfinite(losses["loss"]):
            raise FloatingPointError(f"non-finite training loss {losses['loss'].item()} at step {self.global_step}")
        return losses["loss"]

    def validation_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        outputs, _ = self._step(batch, "val")
        self.val_moda.update([d["xy"] for d in self.detections(outputs, batch["frame"])], self.ground_truth(batch), batch["frame"])

    def on_validation_epoch_end(self) -> None:
        scores = self.val_moda.compute()
        # the metric already gathered every process's frames: syncing averages equal values
        self.log_dict({f"val/{k}": scores[k] for k in ("moda", "modp", "precision", "recall")}, prog_bar=True, sync_dist=True)
        self.val_moda.reset()

    def test_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> None:
        outputs, _ = self._step(batch, "test")
        preds = [d["xy"] for d in self.detections(outputs, batch["frame"])]
        gts = self.ground_truth(batch)
        self.test_moda.update(preds, gts, batch["frame"])
        self._test_rows += [(int(f), p.detach().cpu(), g.detach().cpu()) for f, p, g in zip(batch["frame"], preds, gts)]

    def on_test_epoch_end(self) -> None:
        scores = {k: float(v) for k, v in self.test_moda.compute().items()}
        warn_if_undefined(scores, "test")
        self.log_dict({f"test/{k}": scores[k] for k in ("moda", "modp", "precision", "recall")}, sync_dist=True)
        self.test_moda.reset()
        rows = self._gather_rows(self._test_rows)
        self._test_rows = []
        if self.output_dir is not None and self.trainer.is_global_zero:
            self.write_results(self.output_dir, rows, scores)

    def _gather_rows(self, rows: list) -> list:
        """All processes' (frame, pred, gt) rows, each frame once (distributed samplers repeat frames)."""
        if self.trainer.world_size > 1:
            gathered: list[list] = [None] * self.trainer.world_size  # type: ignore[list-item]
            torch.distributed.all_gather_object(gathered, rows)
            rows = [r for part in gathered for r in part]
        return sorted({r[0]: r for r in rows}.values(), key=lambda r: r[0])

    def write_results(self, out: Path, rows: list, scores: dict[str, float]) -> None:
        """test.txt / gt.txt (reference format), frames.txt (the evaluated frames, so that an empty
        one is scored as empty) and metrics.json in ``out``."""
        out.mkdir(parents=True, exist_ok=True)
        frames = [r[0] for r in rows]
        write_reference(out / "test.txt", frames, [r[1].double().numpy() for r in rows], self.position_grid)
        write_reference(out / "gt.txt", frames, [r[2].double().numpy() for r in rows], self.position_grid)
        write_frames(out / "frames.txt", frames)
        (out / "metrics.json").write_text(json.dumps({**scores, "frames": len(rows)}, indent=2))
        log.info("test results written to %s", out)

    def predict_step(self, batch: dict[str, torch.Tensor], batch_idx: int) -> list[dict]:
        dets = self.detections(self(batch), batch["frame"])
        gts = self.ground_truth(batch)
        return [{"frame": int(f), "xy": d["xy"].cpu(), "score": d["score"].cpu(), "gt": g.cpu()} for f, d, g in zip(batch["frame"], dets, gts)]

    # --- optimisation -----------------------------------------------------------------------
    def total_steps(self) -> int:
        """Optimizer steps of the whole run (OneCycle's length), from the length of the
        DataModule's training loader. Not ``trainer.estimated_stepping_batches``: that makes
        Lightning build and start iterating the training loader before a resumed run's loop
        counters are restored, so the resumed epoch would replay its first batches."""
        t = self.trainer
        if t.datamodule is None:
            return max(1, int(t.estimated_stepping_batches))
        batches = len(t.datamodule.train_dataloader())  # batches of this process per epoch
        limit = t.limit_train_batches
        batches = min(batches, int(limit)) if isinstance(limit, int) else int(batches * limit)
        per_epoch = math.ceil(batches / t.accumulate_grad_batches)
        epochs = t.max_epochs if t.max_epochs is not None and t.max_epochs >= 0 else None
        candidates = [per_epoch * epochs] if epochs is not None else []
        if t.max_steps is not None and t.max_steps >= 0:
            candidates.append(t.max_steps)
        if not candidates:
            raise ConfigError("OneCycle needs a finite run: set trainer.max_epochs or trainer.max_steps")
        return max(1, min(candidates))

    def configure_optimizers(self):
        opt = torch.optim.Adam(self.parameters(), lr=self.hparams.lr, weight_decay=self.hparams.weight_decay)
        steps = self.total_steps()
        sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=self.hparams.lr, total_steps=steps, pct_start=self.hparams.pct_start)
        return {"optimizer": opt, "lr_scheduler": {"scheduler": sched, "interval": "step"}}
