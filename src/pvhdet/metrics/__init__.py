"""Detection metrics: MODA/MODP/precision/recall as a torchmetrics Metric, reference-format result files."""

from pvhdet.metrics.moda import MODA
from pvhdet.metrics.reference import evaluate_files, read_frames, read_reference, write_frames, write_reference

__all__ = ["MODA", "evaluate_files", "read_frames", "read_reference", "write_frames", "write_reference"]
