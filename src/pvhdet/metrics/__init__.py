"""Detection metrics: MODA/MODP/precision/recall as a torchmetrics Metric, reference-format result
files, and statistics over runs (seed spread, paired bootstrap intervals)."""

from pvhdet.metrics.moda import MODA, scores_of_rows
from pvhdet.metrics.result_files import evaluate_files, read_frames, read_reference, write_frames, write_reference
from pvhdet.metrics.statistics import mean_std, paired_difference, read_per_frame, write_per_frame

__all__ = [
    "MODA",
    "evaluate_files",
    "mean_std",
    "paired_difference",
    "read_frames",
    "read_per_frame",
    "read_reference",
    "scores_of_rows",
    "write_frames",
    "write_per_frame",
    "write_reference",
]
