"""The bag-sum primitive: embedding_bag eagerly, a gather + sum while exported; both the same sum."""

from __future__ import annotations

import torch
from torch import nn

from pvhdet.models.bags import weighted_bag_sum


class BagSum(nn.Module):
    def forward(self, table, index, weight):
        return weighted_bag_sum(table, index, weight)


def test_eager_and_exported_forms_give_the_hand_computed_sum():
    g = torch.Generator().manual_seed(0)
    table, index, weight = (
        torch.randn(10, 3, generator=g),
        torch.randint(0, 10, (6, 4), generator=g, dtype=torch.int32),
        torch.rand(6, 4, generator=g),
    )
    by_hand = torch.stack([sum(weight[n, k] * table[index[n, k]] for k in range(4)) for n in range(6)])
    program = torch.export.export(BagSum(), (table, index, weight))
    assert not any("embedding_bag" in str(node.target) for node in program.graph.nodes)  # the exported form
    torch.testing.assert_close(BagSum()(table, index, weight), by_hand)
    torch.testing.assert_close(program.module()(table, index, weight), by_hand)
