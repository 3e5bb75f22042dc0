"""Weighted sums of table rows in fixed-size bags: the one sampling primitive of the lifter,
the occupancy volume and the deformable convolution.

``embedding_bag`` does it in one fused kernel without materialising the gathered rows. While a
model is exported to ONNX the same sum is written as a gather and a reduction
(:func:`onnx_exporting`), since the ONNX exporter lowers ``embedding_bag`` to a loop over the bags
(thousands of times slower in onnxruntime). ``torch.export`` keeps ``embedding_bag`` as one op,
and OpenVINO, which converts that program, runs it as its own ``EmbeddingBagOffsets``: the
gathered rows (a gigabyte at paper scale) are never written there either.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F


def onnx_exporting() -> bool:
    """True while ``torch.onnx.export`` traces the model (``torch.export`` alone: False)."""
    return torch.onnx.is_in_onnx_export()


def weighted_bag_sum(table: torch.Tensor, index: torch.Tensor, weight: torch.Tensor) -> torch.Tensor:
    """``out[n] = sum_k weight[n, k] * table[index[n, k]]``: table R x C, index and weight N x k -> N x C."""
    weight = weight.to(table.dtype)
    if onnx_exporting():
        return (table[index.long()] * weight[..., None]).sum(1)
    return F.embedding_bag(index, table, per_sample_weights=weight, mode="sum")
