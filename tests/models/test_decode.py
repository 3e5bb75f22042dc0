"""BEV decoding (NMS, top-k, threshold, offsets to metres) against hand-worked heatmaps, and the encode/decode round trip."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pvhdet.data.targets import encode_bev_targets
from pvhdet.models.decode import decode_bev
from tests.helpers import TARGET_BEV as BEV


def perfect_head_outputs(targets: dict) -> tuple[torch.Tensor, torch.Tensor]:
    """Logits reproducing the target heatmap and an offset map holding the target offsets."""
    logits = torch.logit(targets["target_center"].clamp(1e-4, 1 - 1e-4))[None]  # 1 x 1 x Y x X
    offset = torch.zeros(1, 2, BEV.ny * BEV.nx)
    mask = targets["target_mask"]
    offset[0][:, targets["target_index"][mask]] = targets["target_offset"][mask].T
    return logits, offset.view(1, 2, BEV.ny, BEV.nx)


def test_encode_decode_round_trip_below_one_millimetre():
    xy = np.array([[1.234, 5.678], [-2.951, -8.999], [2.95, 8.95], [0.0, 0.0], [0.5, 0.05]])
    logits, offset = perfect_head_outputs(encode_bev_targets(xy, BEV, sigma_cells=1.0, max_objects=8))
    (det,) = decode_bev(logits, offset, BEV)
    assert det["xy"].shape == (5, 2) and det["xy"].dtype == torch.float64
    got = det["xy"].numpy()
    for p in xy:
        assert np.min(np.linalg.norm(got - p, axis=1)) < 1e-3
    assert torch.all(det["score"][:-1] >= det["score"][1:])


def test_decode_nms_topk_threshold():
    logits = torch.full((2, 1, 180, 60), -10.0)
    logits[0, 0, 10, 10] = 3.0  # a peak ...
    logits[0, 0, 10, 11] = 2.0  # ... and its weaker neighbour: suppressed by the 3x3 NMS
    logits[0, 0, 50, 30] = 1.0
    logits[0, 0, 90, 40] = 0.0  # sigmoid 0.5
    logits[0, 0, 120, 5] = -1.0  # sigmoid 0.27 < 0.4: below the threshold
    offset = torch.zeros(2, 2, 180, 60)
    dets = decode_bev(logits, offset, BEV)
    # cell (iy, ix) with zero offset is at x = -3 + 0.1 ix, y = -9 + 0.1 iy
    np.testing.assert_allclose(dets[0]["xy"].numpy(), [[-2.0, -8.0], [0.0, -4.0], [1.0, 0.0]], atol=1e-9)
    np.testing.assert_allclose(dets[0]["score"].numpy(), torch.sigmoid(torch.tensor([3.0, 1.0, 0.0])).numpy())
    assert len(dets[1]["xy"]) == 0
    assert len(decode_bev(logits, offset, BEV, k=2)[0]["xy"]) == 2


def test_decode_nan_logits_are_no_detection_and_nan_offsets_go_to_cell_centre():
    logits = torch.full((1, 1, 180, 60), float("nan"))
    offset = torch.zeros(1, 2, 180, 60)
    assert len(decode_bev(logits, offset, BEV)[0]["xy"]) == 0
    logits[0, 0, 20, 30] = 2.0  # a real peak next to NaN cells must survive NMS
    offset[0, :, 20, 30] = float("nan")
    (det,) = decode_bev(logits, offset, BEV, threshold=0.0)
    np.testing.assert_allclose(det["xy"].numpy(), [[-3.0 + 3.05, -9.0 + 2.05]], atol=1e-9)


def test_decode_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match="offset"):
        decode_bev(torch.zeros(1, 1, 180, 60), torch.zeros(1, 2, 180, 61), BEV)
    with pytest.raises(ValueError, match="BEV grid"):
        decode_bev(torch.zeros(1, 1, 10, 10), torch.zeros(1, 2, 10, 10), BEV)
