"""Lightning callbacks: figures of chosen validation frames written during training."""

from __future__ import annotations

from pathlib import Path

import lightning as L

from pvhdet.viz.inspect import sample_figures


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
