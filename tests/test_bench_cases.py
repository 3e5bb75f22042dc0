"""`pvhdet bench`'s reference cases and ratio rows: the bare ResNet-18 trunk the forward is held
to, and each ratio computed from the two cases it names, in the same run."""

from __future__ import annotations

import pytest
import torch

from pvhdet.perf.cases import case_fn
from pvhdet.perf.inputs import SCALES
from pvhdet.perf.runner import ratios


def test_the_bare_trunk_is_resnet18_layers_1_to_3_on_the_scales_views():
    """ResNet-18's layer3 has 256 channels at stride 16: 7 views of 144 x 256 give 7 x 256 x 9 x 16."""
    torch.manual_seed(0)
    out = case_fn("trunk_resnet18", "cpu", 4)()
    V, (H, W) = SCALES["cpu"].views, SCALES["cpu"].image
    assert out.shape == (V, 256, H // 16, W // 16)
    assert torch.isfinite(out).all() and out.abs().max() > 0


def row(case: str, seconds: float, mb: float = 100.0, scale: str = "paper") -> dict:
    return {"case": case, "scale": scale, "nz": 4, "median_s": seconds, "peak_extra_mb": mb}


def test_ratios_pair_each_case_with_its_reference_at_the_same_scale():
    """Hand-worked: an 8 s OpenVINO forward against a 6.4 s trunk is 1.25, against a 10 s eager
    forward 0.8; a trunk measured at another scale is not a reference."""
    rows = [
        row("trunk_resnet18", 6.4, 400),
        row("forward_pvh", 10.0, 600),
        row("forward_pvh_openvino", 8.0, 1200),
        row("trunk_resnet18", 0.2, scale="cpu"),
    ]
    got = {(q["case"], q["reference"], q["scale"]): q for q in ratios(rows)}
    assert got[("forward_pvh_openvino", "trunk_resnet18", "paper")]["time_ratio"] == pytest.approx(1.25)
    assert got[("forward_pvh_openvino", "forward_pvh", "paper")]["time_ratio"] == pytest.approx(0.8)
    assert got[("forward_pvh_openvino", "forward_pvh", "paper")]["memory_ratio"] == pytest.approx(2.0)
    assert got[("forward_pvh", "trunk_resnet18", "paper")]["time_ratio"] == pytest.approx(10.0 / 6.4)
    assert not any(scale == "cpu" for _, _, scale in got)
