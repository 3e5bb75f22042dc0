"""Evaluation: BEV decoding (NMS, top-k), the MODA/MODP metric, reference-format result files."""

from pvhdet.metrics.decode import decode_bev
from pvhdet.metrics.moda import MODA
from pvhdet.metrics.reference import evaluate_files, read_frames, read_reference, write_frames, write_reference

__all__ = ["MODA", "decode_bev", "evaluate_files", "read_frames", "read_reference", "write_frames", "write_reference"]
