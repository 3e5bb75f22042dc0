"""Frame statistics (pvhdet.models.frame_norm): BatchNorm at inference normalised by its input's
own statistics, checked against the formula computed by hand, and the detector's per-frame use."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from pvhdet.commands.build import apply_norm_stats
from pvhdet.errors import ConfigError
from pvhdet.models.frame_norm import set_frame_statistics, uses_frame_statistics
from tests.helpers import module_for
from tests.models.test_detector import tiny_batch


def trained_bn(channels: int = 4) -> nn.BatchNorm2d:
    """A BatchNorm2d in eval mode whose running statistics and affine are far from the identity."""
    bn = nn.BatchNorm2d(channels)
    with torch.no_grad():
        bn.running_mean.fill_(5.0)
        bn.running_var.fill_(9.0)
        bn.weight.copy_(torch.linspace(0.5, 2.0, channels))
        bn.bias.copy_(torch.linspace(-1.0, 1.0, channels))
    return bn.eval()


def test_frame_statistics_follow_the_formula_and_leave_the_running_ones_alone():
    bn = trained_bn()
    x = torch.randn(3, 4, 5, 6) * 2.0 + 1.0
    state = {k: v.clone() for k, v in bn.state_dict().items()}
    running = bn(x)
    assert set_frame_statistics(bn) == 1 and uses_frame_statistics(bn)
    out = bn(x)
    mean = x.mean(dim=(0, 2, 3), keepdim=True)
    var = x.var(dim=(0, 2, 3), unbiased=False, keepdim=True)
    by_hand = (x - mean) / torch.sqrt(var + bn.eps) * bn.weight.view(1, -1, 1, 1) + bn.bias.view(1, -1, 1, 1)
    torch.testing.assert_close(out, by_hand)
    assert not torch.allclose(out, running, atol=1e-2)
    assert all(torch.equal(v, state[k]) for k, v in bn.state_dict().items())  # nothing learned or counted
    set_frame_statistics(bn, False)
    assert not uses_frame_statistics(bn)
    torch.testing.assert_close(bn(x), running)


def test_training_is_unchanged_by_frame_statistics():
    plain, switched = trained_bn().train(), trained_bn().train()
    set_frame_statistics(switched)
    x = torch.randn(2, 4, 3, 3)
    torch.testing.assert_close(switched(x), plain(x))
    torch.testing.assert_close(switched.running_mean, plain.running_mean)  # both updated alike


def test_the_detector_normalises_each_frame_by_its_own_views():
    """A batch of two frames gives each frame what it gives alone (frames never share statistics),
    and not what the running statistics give; the switch reaches the encoder only."""
    net = module_for(["occupancy=pvh", "fusion=mult_concat"]).net.eval()
    batch = tiny_batch(B=2)
    batch["images"][1] = batch["images"][1] * 0.3 + 0.5  # another exposure
    with torch.no_grad():
        running = net(batch)["center"]
        net.use_frame_statistics()
        both = net(batch)["center"]
        alone = [net({k: v[b : b + 1] for k, v in batch.items()})["center"] for b in range(2)]
    assert net.frame_statistics and uses_frame_statistics(net.encoder) and not uses_frame_statistics(net.decoder)
    torch.testing.assert_close(both, torch.cat(alone), rtol=1e-4, atol=1e-5)
    assert not torch.allclose(both, running, atol=1e-4)


@pytest.mark.parametrize("value", ["frame", "running"])
def test_norm_stats_reaches_the_loaded_network(value):
    net = module_for([]).net
    apply_norm_stats(net, value)
    assert net.frame_statistics == (value == "frame")


def test_an_unknown_norm_stats_is_refused():
    with pytest.raises(ConfigError, match="norm_stats must be one of running, frame"):
        apply_norm_stats(module_for([]).net, "batch")
