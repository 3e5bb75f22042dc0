"""LightningModule: the training and evaluation logic around :class:`MultiviewDetector`.

The detector is built from the Hydra configs of its parts (``net``) by
:func:`pvhdet.models.build_detector`, the one construction path; the optimiser and scheduler
from ``_partial_`` configs; all are stored as hyper-parameters so
``DetectorLitModule.load_from_checkpoint(path)`` needs nothing else. Logs ``train/*`` and ``val/*``
losses and ``val/moda``, ``val/modp``, ``val/precision``, ``val/recall`` (the MODA metric drives
checkpointing) and, with a silhouette head, ``val/mask_iou`` and ``test/mask_iou``: the pooled IoU
of its masks on its own grid (logits > 0) with the targets' (share of person >= 0.5). A test leaves its per-frame results in :attr:`DetectorLitModule.test_results`; the
result files are written from there by :class:`~pvhdet.lit.callbacks.TestResultFiles`.
"""

from __future__ import annotations

import inspect
import logging
import math
from dataclasses import dataclass
from functools import partial
from typing import Any

import hydra
import lightning as L
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from torchmetrics.classification import BinaryJaccardIndex

from pvhdet.errors import ConfigError
from pvhdet.geometry import VoxelGrid, WorldGrid
from pvhdet.metrics import MODA
from pvhdet.models import build_detector
from pvhdet.models.decode import DECODE_DEFAULTS, decode_bev
from pvhdet.models.ensemble import DetectorEnsemble
from pvhdet.models.losses import DetectionLoss
from pvhdet.records import Batch, DetectorOutputs

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TestResults:
    """What a test produced: the metrics and, per evaluated frame (ascending, each once), the
    predicted positions (N x 2 world metres) with their scores (N) and the ground truth (M x 2)."""

    metrics: dict[str, float]
    frames: list[int]
    predictions: list[torch.Tensor]
    confidences: list[torch.Tensor]
    ground_truth: list[torch.Tensor]
    per_frame: np.ndarray  # F x 7: the metric's rows (frame, TP, FP, FN, N_gt, sum(1 - d/t), N_pred)


def warn_if_undefined(scores: dict[str, float], split: str) -> None:
    """Say so when the split has no ground-truth people: MODA, MODP and recall are then NaN."""
    if scores.get("n_gt", 1) == 0:
        log.warning("the %s frames have no annotated people inside the BEV grid: MODA, MODP and recall are undefined (NaN)", split)


def _grid(fields: dict) -> WorldGrid:
    """A WorldGrid from its stored fields (a checkpoint keeps ``origin`` as a list)."""
    return WorldGrid(**{**fields, "origin": tuple(fields["origin"])})


def _plain(cfg: Any) -> Any:
    return OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg


class DetectorLitModule(L.LightningModule):
    """Training/evaluation logic of any detector the parts build (the baseline and the PVH models
    alike). ``grid`` holds the fields of the run's :class:`~pvhdet.geometry.VoxelGrid` (kept as
    :attr:`grid`, its BEV grid as :attr:`bev_grid`), ``position_grid`` the WorldGrid fields of the
    annotations' positionID grid; ``data`` (the DataModule arguments it was trained with) lets notebooks
    and ``predict`` rebuild inputs."""

    def __init__(
        self,
        net: dict,
        grid: dict,
        position_grid: dict,
        optimizer: dict,
        scheduler: dict,
        loss: dict | None = None,
        decode: dict | None = None,
        threshold_m: float = 0.5,
        compile: bool = False,
        data: dict | None = None,
    ) -> None:
        super().__init__()
        self.save_hyperparameters({k: _plain(v) for k, v in locals().items() if k not in ("self", "__class__")})
        self.grid = VoxelGrid.from_fields(self.hparams.grid)
        self.bev_grid, self.position_grid = self.grid.bev, _grid(self.hparams.position_grid)
        self.net = build_detector(grid=self.grid, **self.hparams.net)
        self.criterion = DetectionLoss(**(self.hparams.loss or {}))
        self.decode_cfg = {**DECODE_DEFAULTS, **(self.hparams.decode or {})}  # every option decode_bev takes
        self.val_moda = MODA(threshold_m=threshold_m)
        self.test_moda = MODA(threshold_m=threshold_m)
        self.mask_iou = torch.nn.ModuleDict({"val": BinaryJaccardIndex(), "test": BinaryJaccardIndex()} if self.net.has_silhouette_head else {})
        self.test_results: TestResults | None = None  # the last test's, for the result-file callback
        self._test_rows: list[tuple[int, torch.Tensor, torch.Tensor, torch.Tensor]] = []  # frame, xy, score, gt
        self._forward = torch.compile(self.net) if compile else self.net
        self.ensemble_files: list[str] | None = None  # set by join(): the members' checkpoints

    def join(self, others: list[DetectorLitModule], files: list[str]) -> None:
        """Run from now on as one detector with ``others`` (loaded modules of the same BEV grid
        and input size, the caller's check): :attr:`net` becomes the
        :class:`~pvhdet.models.ensemble.DetectorEnsemble` of this module's net and theirs, and
        :attr:`ensemble_files` the checkpoints of all members (this one's first), for the test's
        metrics.json. Its weights are then no longer one checkpoint's: test it with ``ckpt_path=None``."""
        self.net = DetectorEnsemble([self.net, *(m.net for m in others)])
        self._forward = self.net
        self.ensemble_files = list(files)

    # --- core -----------------------------------------------------------------------------
    def forward(self, batch: Batch, image_heads: bool = True) -> DetectorOutputs:
        """The detector's outputs (``image_heads=False``: the BEV ones only, see MultiviewDetector)."""
        return self._forward(batch, image_heads=image_heads)

    def detections(self, outputs: DetectorOutputs, frames: torch.Tensor | None = None) -> list[dict[str, torch.Tensor]]:
        """Per-sample world-metre detections ``{"xy": N x 2, "score": N}`` of a forward's outputs.

        Non-finite heatmap cells never become detections (see ``decode_bev``); the frames that
        have any are logged as a warning, since they mean a diverged model or broken inputs."""
        center = outputs["center"].float()
        broken = ~torch.isfinite(center).flatten(1).all(1)
        if broken.any():
            which = frames[broken].tolist() if frames is not None else broken.nonzero()[:, 0].tolist()
            log.warning("frame(s) %s: the BEV heatmap has non-finite values (diverged model or broken inputs); those cells give no detections", which)
        return decode_bev(center, outputs["offset"].float(), self.bev_grid, **self.decode_cfg)

    @staticmethod
    def ground_truth(batch: Batch) -> list[torch.Tensor]:
        return [xy[m] for xy, m in zip(batch["world_xy"], batch["world_mask"])]

    def _step(self, batch: Batch, stage: str) -> tuple[dict, dict]:
        outputs = self(batch)
        losses = self.criterion(outputs, batch)
        bs = batch["images"].shape[0]
        terms = {f"{stage}/{k}": v for k, v in losses.items() if k != "loss"}
        # epoch means over every process (one all-reduce per term; a no-op in one process)
        self.log_dict(terms, on_step=stage == "train", on_epoch=True, batch_size=bs, sync_dist=True)
        self.log(f"{stage}/loss", losses["loss"], on_step=stage == "train", on_epoch=True, batch_size=bs, prog_bar=True, sync_dist=True)
        if stage in self.mask_iou and "target_img_silhouette" in batch:
            metric = self.mask_iou[stage]
            metric.update(torch.sigmoid(outputs["img_silhouette"].float()), batch["target_img_silhouette"].flatten(0, 1) >= 0.5)
            self.log(f"{stage}/mask_iou", metric, on_step=False, on_epoch=True, batch_size=bs)
        return outputs, losses

    def training_step(self, batch: Batch, batch_idx: int) -> torch.Tensor:
        _outputs, losses = self._step(batch, "train")
        if not torch.isfinite(losses["loss"]):
            raise FloatingPointError(f"non-finite training loss {losses['loss'].item()} at step {self.global_step}")
        return losses["loss"]

    def validation_step(self, batch: Batch, batch_idx: int) -> None:
        outputs, _ = self._step(batch, "val")
        self.val_moda.update([d["xy"] for d in self.detections(outputs, batch["frame"])], self.ground_truth(batch), batch["frame"])

    def on_validation_epoch_end(self) -> None:
        scores = self.val_moda.compute()
        # the metric already gathered every process's frames: syncing averages equal values
        self.log_dict({f"val/{k}": scores[k] for k in ("moda", "modp", "precision", "recall")}, prog_bar=True, sync_dist=True)
        self.val_moda.reset()

    def test_step(self, batch: Batch, batch_idx: int) -> None:
        outputs, _ = self._step(batch, "test")
        dets = self.detections(outputs, batch["frame"])
        gts = self.ground_truth(batch)
        self.test_moda.update([d["xy"] for d in dets], gts, batch["frame"])
        self._test_rows += [(int(f), d["xy"], d["score"], g.detach().cpu()) for f, d, g in zip(batch["frame"], dets, gts)]

    def on_test_epoch_end(self) -> None:
        scores = {k: float(v) for k, v in self.test_moda.compute().items()}
        warn_if_undefined(scores, "test")
        self.log_dict({f"test/{k}": scores[k] for k in ("moda", "modp", "precision", "recall")}, sync_dist=True)
        per_frame = self.test_moda.frame_rows()
        self.test_moda.reset()
        rows = self._gather_rows(self._test_rows)
        self._test_rows = []
        columns = [list(column) for column in zip(*rows)] if rows else [[], [], [], []]
        self.test_results = TestResults(scores, *columns, per_frame=per_frame)

    def _gather_rows(self, rows: list) -> list:
        """All processes' (frame, ...) rows, each frame once (distributed samplers repeat frames)."""
        if self.trainer.world_size > 1:
            gathered: list[list] = [None] * self.trainer.world_size  # type: ignore[list-item]
            torch.distributed.all_gather_object(gathered, rows)
            rows = [r for part in gathered for r in part]
        return sorted({r[0]: r for r in rows}.values(), key=lambda r: r[0])

    def predict_step(self, batch: Batch, batch_idx: int) -> list[dict]:
        dets = self.detections(self(batch, image_heads=False), batch["frame"])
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
        """The ``optimizer`` config (``_partial_``, e.g. Adam) over every parameter and the
        ``scheduler`` config (``_partial_``, e.g. OneCycleLR) stepped per optimiser step; a
        scheduler that takes ``total_steps`` gets the run's length (:meth:`total_steps`)."""
        opt = hydra.utils.instantiate(self.hparams.optimizer)(params=self.parameters())
        make_scheduler = hydra.utils.instantiate(self.hparams.scheduler)
        if "total_steps" in inspect.signature(make_scheduler.func).parameters:
            make_scheduler = partial(make_scheduler, total_steps=self.total_steps())
        return {"optimizer": opt, "lr_scheduler": {"scheduler": make_scheduler(optimizer=opt), "interval": "step"}}
