"""The bag-sum primitive: embedding_bag eagerly and under torch.export, a gather + sum while
exported to ONNX; all three the same sum."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from torch import nn

from pvhdet.models.bags import weighted_bag_sum


class BagSum(nn.Module):
    def forward(self, table, index, weight):
        return weighted_bag_sum(table, index, weight)


def bags() -> tuple[tuple[torch.Tensor, ...], torch.Tensor]:
    """A table, index and weight, and their weighted bag sums computed by hand."""
    g = torch.Generator().manual_seed(0)
    table, index, weight = (
        torch.randn(10, 3, generator=g),
        torch.randint(0, 10, (6, 4), generator=g, dtype=torch.int32),
        torch.rand(6, 4, generator=g),
    )
    by_hand = torch.stack([sum(weight[n, k] * table[index[n, k]] for k in range(4)) for n in range(6)])
    return (table, index, weight), by_hand


def test_eager_and_torch_export_forms_give_the_hand_computed_sum():
    inputs, by_hand = bags()
    program = torch.export.export(BagSum(), inputs)
    assert any("embedding_bag" in str(node.target) for node in program.graph.nodes)  # one fused op (what OpenVINO converts)
    torch.testing.assert_close(BagSum()(*inputs), by_hand)
    torch.testing.assert_close(program.module()(*inputs), by_hand)


def test_the_onnx_form_is_a_gather_and_a_sum_and_gives_the_hand_computed_sum(tmp_path):
    onnx = pytest.importorskip("onnx")
    ort = pytest.importorskip("onnxruntime")
    inputs, by_hand = bags()
    path = tmp_path / "bags.onnx"
    torch.onnx.export(BagSum(), inputs, str(path), dynamo=True, external_data=False, input_names=["table", "index", "weight"])
    ops = {node.op_type for node in onnx.load(str(path)).graph.node}
    assert "Loop" not in ops and ops & {"Gather", "GatherND"}  # not the exporter's per-bag loop
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    got = session.run(None, dict(zip(["table", "index", "weight"], (x.numpy() for x in inputs))))[0]
    np.testing.assert_allclose(got, by_hand.numpy(), rtol=1e-6, atol=1e-6)
