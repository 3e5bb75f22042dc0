"""Assignment on cost matrices (pvhdet.tracking.association), by hand."""

from __future__ import annotations

import numpy as np

from pvhdet.tracking.association import assign, assign_beneficial, associate
from pvhdet.tracking.kalman import ConstantVelocityKalman


def test_assign_takes_the_most_pairs_then_the_least_cost():
    # Row 0 could take col 0 at cost 1 (the cheapest pair), but then row 1 gets nothing: two pairs
    # (0-1 at 2, 1-0 at 2, total 4) beat one. Not allowed pairs are never returned.
    cost = np.array([[1.0, 2.0], [2.0, 50.0]])
    allowed = np.array([[True, True], [True, False]])
    assert sorted(assign(cost, allowed)) == [(0, 1), (1, 0)]


def test_assign_beneficial_takes_only_pairs_that_pay():
    # worth 5: pairs cost 1 and 2 pay (gain -4, -3); the 7 does not, even though it is allowed and
    # its row and column are free. Two paying pairs (gain -4 - 3 = -7) beat one cheaper blocking
    # pair (0-0 at 0.5, gain -4.5).
    cost = np.array([[0.5, 1.0, 9.0], [2.0, 9.0, 9.0], [9.0, 9.0, 7.0]])
    allowed = np.ones((3, 3), dtype=bool)
    assert sorted(assign_beneficial(cost, allowed, worth=5.0)) == [(0, 1), (1, 0)]


def test_associate_gates_on_each_filters_own_covariance():
    # Two filters at (0, 0): a newborn one (velocity unknown) and one that has walked along +x at
    # 1 m/s (velocity known). Predicted 0.5 s on, a detection at (0.5, 0.9) is 0.9 m sideways of the
    # walker's prediction (0.5, 0) (its squared Mahalanobis distance far above 16) but fits the
    # newborn's wide uncertainty.
    newborn = ConstantVelocityKalman(np.zeros(2), 0.3, 0.1, 1.5)
    walker = ConstantVelocityKalman(np.array([-2.0, 0.0]), 0.3, 0.1, 1.5)
    for k in range(1, 5):
        walker.predict(0.5)
        walker.update(np.array([-2.0 + 0.5 * k, 0.0]))
    for kf in (newborn, walker):
        kf.predict(0.5)
    detection = np.array([[0.5, 0.9]])
    assert associate([walker], detection, gate=16.0, gate_m=1.5) == []
    assert associate([newborn], detection, gate=16.0, gate_m=1.5) == [(0, 0)]
    assert associate([newborn], detection, gate=16.0, gate_m=1.0) == []  # 1.03 m: beyond the cap
