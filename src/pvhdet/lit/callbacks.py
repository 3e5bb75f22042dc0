"""Lightning callbacks: the test's result files, figures of chosen validation frames, and a thread
count that follows a file."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import lightning as L
import torch

from pvhdet.data.detections import write_detections
from pvhdet.hardware import AUTO, choose_precision, machine_line
from pvhdet.metrics import write_frames, write_per_frame, write_reference
from pvhdet.viz.inspect import sample_figures

log = logging.getLogger(__name__)


class TestResultFiles(L.Callback):
    """After a test, write into ``dirpath`` (by the first process only):

    - ``test.txt`` / ``gt.txt``: predictions and ground truth in the reference ``frame x y`` format
      on the positionID grid (:func:`pvhdet.metrics.write_reference`);
    - ``frames.txt``: the evaluated frames, so that an empty one is scored as empty;
    - ``detections.csv`` / ``.json``: the predictions with their scores (what ``pvhdet track
      detections=...`` tracks), and ``frame_rate.txt`` when the data's layout knows its rate;
    - ``per_frame.csv``: each frame's TP, FP, FN, ground truth, MODP sum and predictions (what
      paired, per-frame statistics such as ``pvhdet collect``'s bootstrap intervals need);
    - ``metrics.json``: the scores, the number of frames, the checkpoint file that was tested (an
      ensemble's: the list of its members' paths), and
      under ``run`` the numeric precision the test ran in, why (``requested_precision`` is the
      config's ``trainer.precision``; see :func:`pvhdet.hardware.choose_precision`), the machine,
      the encoder's BatchNorm statistics (``norm_stats``: running or frame) and the heatmap decoding
      options used (``decode``).
    """

    def __init__(self, dirpath: str | Path, requested_precision: str = AUTO) -> None:
        self.dirpath = Path(dirpath)
        self.requested_precision = str(requested_precision)

    def on_test_end(self, trainer: L.Trainer, pl_module) -> None:
        results = pl_module.test_results
        if results is None or not trainer.is_global_zero:
            return
        out = self.dirpath
        out.mkdir(parents=True, exist_ok=True)
        grid = pl_module.position_grid
        write_reference(out / "test.txt", results.frames, [p.double().numpy() for p in results.predictions], grid)
        write_reference(out / "gt.txt", results.frames, [g.double().numpy() for g in results.ground_truth], grid)
        write_frames(out / "frames.txt", results.frames)
        write_per_frame(out / "per_frame.csv", results.per_frame)
        predictions = [p.double().numpy() for p in results.predictions]
        write_detections(out, results.frames, predictions, [c.numpy() for c in results.confidences], grid, frame_rate=layout_frame_rate(trainer))
        checkpoint = pl_module.ensemble_files or (Path(trainer.ckpt_path).name if trainer.ckpt_path else None)
        device = trainer.strategy.root_device.type
        run = {
            "precision": str(trainer.precision),
            "precision_reason": choose_precision(self.requested_precision, device).reason,
            "machine": machine_line(device),
            "norm_stats": "frame" if pl_module.net.frame_statistics else "running",
            "decode": pl_module.decode_cfg,
        }
        (out / "metrics.json").write_text(
            json.dumps({**results.metrics, "frames": len(results.frames), "checkpoint": checkpoint, "run": run}, indent=2)
        )
        log.info("test results written to %s", out)


def layout_frame_rate(trainer: L.Trainer) -> float | None:
    """The frame rate of the trainer's dataset layout (frame numbers per second), None when the
    trainer has no dataset with a layout or the layout does not know it."""
    layout = getattr(getattr(trainer, "datamodule", None), "layout", None)
    return getattr(layout, "frame_rate", None)


class FigureCallback(L.Callback):
    """Every ``every_n_epochs`` validation epochs, draw the heatmap / views / occupancy figures of
    the validation frames at ``indices`` into ``<output_dir>/figures``."""

    def __init__(self, every_n_epochs: int = 1, indices: tuple[int, ...] = (0,), dirname: str = "figures") -> None:
        self.every_n_epochs = every_n_epochs
        self.indices = tuple(indices)
        self.dirname = dirname

    def on_validation_epoch_end(self, trainer: L.Trainer, pl_module) -> None:
        epoch = trainer.current_epoch
        if trainer.sanity_checking or not trainer.is_global_zero or (epoch + 1) % self.every_n_epochs:
            return
        dataset = trainer.datamodule.datasets["val"]
        out = Path(trainer.default_root_dir) / self.dirname
        for i in self.indices:
            if i < len(dataset):
                sample_figures({"model": pl_module}, dataset[i], out, f"epoch{epoch:03d}")


class SharedThreads(L.Callback):
    """Follow a thread count that another process may change while this one runs: before every
    training, validation and test batch, when ``path`` holds an integer >= 1 other than torch's
    intra-op thread count, set that count. ``pvhdet demo`` uses it for its side-by-side fits: when
    one model's run ends, its cores go to the runs still going (a one-line file read per batch). A
    missing or unreadable file changes nothing."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def follow(self) -> None:
        try:
            threads = int(self.path.read_text())
        except (OSError, ValueError):
            return
        if threads >= 1 and threads != torch.get_num_threads():
            log.info("%s: %d -> %d threads", self.path, torch.get_num_threads(), threads)
            torch.set_num_threads(threads)

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        self.follow()

    def on_validation_batch_start(self, trainer, pl_module, batch, batch_idx, dataloader_idx=0) -> None:
        self.follow()

    def on_test_batch_start(self, trainer, pl_module, batch, batch_idx, dataloader_idx=0) -> None:
        self.follow()
