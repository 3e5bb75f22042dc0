"""Several detectors as one (`pvhdet.models.ensemble`): the averaging rule against a hand-worked
case, an ensemble's forward against its members' own outputs, members that need different inputs
refused."""

from __future__ import annotations

import math

import pytest
import torch

from pvhdet.models.ensemble import DetectorEnsemble, mean_outputs
from tests.helpers import module_for
from tests.models.test_detector import tiny_batch


def logit(p: float) -> float:
    return math.log(p / (1 - p))


def test_logit_maps_average_as_probabilities_and_the_others_as_values():
    """Centre logits of probabilities 0.2 and 0.6 give probability 0.4 (not the mean logit's
    0.366...); offsets 1 and 3 give 2; occupancy 0.1 and 0.5 give 0.3."""
    a = {"center": torch.full((1, 1, 2, 2), logit(0.2)), "offset": torch.ones(1, 2, 2, 2), "occupancy": torch.full((1, 1, 1, 2, 2), 0.1)}
    b = {"center": torch.full((1, 1, 2, 2), logit(0.6)), "offset": torch.full((1, 2, 2, 2), 3.0), "occupancy": torch.full((1, 1, 1, 2, 2), 0.5)}
    mean = mean_outputs([a, b])
    assert torch.sigmoid(mean["center"]) == pytest.approx(torch.full((1, 1, 2, 2), 0.4), abs=1e-6)
    assert mean["offset"] == pytest.approx(torch.full((1, 2, 2, 2), 2.0))
    assert mean["occupancy"] == pytest.approx(torch.full((1, 1, 1, 2, 2), 0.3))
    with pytest.raises(ValueError, match="differ in their keys"):
        mean_outputs([a, {k: v for k, v in b.items() if k != "occupancy"}])


def tiny_net(seed: int, overrides=("occupancy=pvh", "fusion=mult_concat")):
    torch.manual_seed(seed)
    return module_for(list(overrides)).net.eval()


@torch.no_grad()
def test_an_ensemble_outputs_the_mean_of_its_members_and_of_one_net_twice_that_net():
    first, second = tiny_net(0), tiny_net(1)
    batch = tiny_batch()
    own = [first(batch), second(batch)]
    joint = DetectorEnsemble([first, second])(batch)
    assert joint.keys() == own[0].keys() >= {"center", "offset", "img_center", "occupancy"}
    for key in joint:
        assert torch.allclose(joint[key], mean_outputs(own)[key])
    assert not torch.allclose(torch.sigmoid(joint["center"]), torch.sigmoid(own[0]["center"]), atol=1e-4)
    twice = DetectorEnsemble([first, first])(batch)
    assert torch.allclose(torch.sigmoid(twice["center"]), torch.sigmoid(own[0]["center"]), atol=1e-6)
    assert torch.allclose(twice["offset"], own[0]["offset"], atol=1e-6)


def test_members_must_agree_on_what_a_batch_serves_them():
    """A PVH model needs silhouettes, a baseline does not: one batch cannot serve both."""
    pvh, baseline = tiny_net(0), tiny_net(0, ("occupancy=none", "fusion=none"))
    with pytest.raises(ValueError, match="differ in needs_silhouettes"):
        DetectorEnsemble([pvh, baseline])
    with pytest.raises(ValueError, match="at least two members"):
        DetectorEnsemble([pvh])


def test_frame_statistics_reach_every_member():
    ensemble = DetectorEnsemble([tiny_net(0), tiny_net(1)])
    ensemble.use_frame_statistics(True)
    assert ensemble.frame_statistics and all(m.frame_statistics for m in ensemble.members)
    ensemble.use_frame_statistics(False)
    assert not any(m.frame_statistics for m in ensemble.members)
