"""Variance components and study sizes: an exactly additive case worked by hand, and a simulated
pilot whose components predict the spread of the difference in studies of another size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pvhdet.metrics.moda import scores_of_sums
from pvhdet.metrics.power import Components, components, frames_needed, plan
from pvhdet.metrics.statistics import pooled
from tests.metrics.simulated import Study


def rows(errors: np.ndarray, people: int = 100) -> np.ndarray:
    """Per-frame rows of frames 0.. with ``errors`` misses each (no false positives)."""
    F = len(errors)
    return np.stack([np.arange(F), people - errors, np.zeros(F), errors, np.full(F, people), np.zeros(F), people - errors], axis=1).astype(float)


def test_components_of_an_additive_difference_are_its_two_spreads():
    # 100 people a frame and a perfect run, so x[s, i] = errors of the reference = A[s] + B[i]
    # exactly: no seed x frame term. B is constant over blocks of 5 frames, so the block means are
    # A[s] + beta[j]: seed = Var(A), frame = 5 Var(beta) (per frame, a block of 5 moving as one).
    # The scene's last block (frames 20-21) is shorter and left out.
    A = np.array([0, 2, 7])
    beta = np.array([1, 4, 0, 3])
    B = np.r_[np.repeat(beta, 5), [9, 9]]
    reference = {str(s): rows(A[s] + B) for s in range(3)}
    run = {str(s): rows(np.zeros(22, dtype=int)) for s in range(3)}
    c = components(run, reference, block_frames=5)
    assert c.seed == pytest.approx(np.var(A, ddof=1))
    assert c.frame == pytest.approx(5 * np.var(beta, ddof=1))
    assert c.residual == pytest.approx(0.0, abs=1e-12)


def test_frames_needed_is_the_smallest_that_reaches_the_half_width():
    c = Components(seed=0.2, frame=2.0, residual=8.0)
    frames = frames_needed(c, seeds=5, half_width=0.5)
    assert c.half_width(5, frames) <= 0.5 < c.half_width(5, frames - 1)
    # The seed term alone: 1.96 sqrt(0.2 / 5) = 0.39 < 0.5 here; with 4 times the seed variance it is 0.78.
    assert frames_needed(Components(seed=0.8, frame=1.0, residual=4.0), seeds=5, half_width=0.5) is None
    floors = {r["seeds"]: r["floor"] for r in plan(c, 0.5, range(2, 6))}
    assert floors[4] == pytest.approx(1.959964 * math.sqrt(0.2 / 4))


def test_a_pilots_components_predict_the_spread_of_the_difference_at_another_size():
    rng = np.random.default_rng(3)
    # A large pilot: 200 seeds a row, 10 scenes of 40 frames.
    a, b = Study(seeds=200, scenes=10, frames=40).draw(rng)
    c = components(a, b, block_frames=10)
    truth = Study()
    assert c.seed == pytest.approx(truth.seed_variance(), rel=0.3)
    assert c.frame == pytest.approx(truth.correlated * truth.frame_variance(), rel=0.4)  # 5 frames move as one
    # The study size planned for: 5 seeds, 5 scenes of 20 frames; its difference over 500 draws.
    diffs = []
    for _ in range(500):
        x, y = truth.draw(rng)
        sums = lambda runs: pooled(np.stack(list(runs.values())), np.ones((1, len(runs))), np.ones((1, 100)))
        diffs.append(scores_of_sums(sums(x))["moda"][0] - scores_of_sums(sums(y))["moda"][0])
    assert np.mean(diffs) == pytest.approx(truth.true_difference, abs=0.1)
    assert math.sqrt(c.variance(5, 100)) == pytest.approx(np.std(diffs, ddof=1), rel=0.15)
