"""Simulated studies with known variance components, for the interval and power tests.

Two configurations, each trained with ``seeds`` seeds and tested on ``scenes`` x ``frames`` frames
of ``people`` people. Per frame, a run's errors are FN ~ Binomial(people, p / 2) and FP ~
Binomial(people, p / 2) with the error rate

    p = mu[config] + u[config, seed] + v[frame] + (h[frame] for the first configuration),

u ~ U(-seed_range, seed_range) the training variance, v ~ U(-frame_range, frame_range) a frame's
difficulty for both configurations, h ~ U(-gain_range, gain_range) what a frame does to the first
configuration only; v and h are constant over runs of ``correlated`` consecutive frames of a scene.
Every random term has mean 0, so the true MODA difference (first minus second) over the population
of seeds and scenes is ``100 (mu[1] - mu[0])``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pvhdet.frame_ids import FOLDER_STRIDE


@dataclass(frozen=True)
class Study:
    seeds: int = 5
    scenes: int = 5
    frames: int = 20  # per scene
    people: int = 20
    mu: tuple[float, float] = (0.10, 0.11)
    seed_range: float = 0.02
    frame_range: float = 0.03
    gain_range: float = 0.02
    correlated: int = 5

    @property
    def true_difference(self) -> float:
        return 100.0 * (self.mu[1] - self.mu[0])

    def seed_variance(self) -> float:
        """σa² of :mod:`pvhdet.metrics.power`: Var of 100 (u_second - u_first)."""
        return 1e4 * 2 * self.seed_range**2 / 3

    def frame_variance(self) -> float:
        """σb²: Var of 100 h (the first configuration's frame term)."""
        return 1e4 * self.gain_range**2 / 3

    def draw(self, rng: np.random.Generator) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Per-frame rows (``per_frame.csv`` columns) of both configurations, keyed by seed label."""
        n_frames = self.scenes * self.frames
        ids = np.array([(k + 1) * FOLDER_STRIDE + f for k in range(self.scenes) for f in range(self.frames)], dtype=np.float64)
        piece = np.array([k * self.frames + f // self.correlated for k in range(self.scenes) for f in range(self.frames)])
        v = rng.uniform(-self.frame_range, self.frame_range, piece.max() + 1)[piece]
        h = rng.uniform(-self.gain_range, self.gain_range, piece.max() + 1)[piece]
        out = []
        for config, mu in enumerate(self.mu):
            runs = {}
            for s in range(self.seeds):
                p = mu + rng.uniform(-self.seed_range, self.seed_range) + v + (h if config == 0 else 0.0)
                fn, fp = rng.binomial(self.people, p / 2), rng.binomial(self.people, p / 2)
                tp = self.people - fn
                runs[str(s)] = np.stack([ids, tp, fp, fn, np.full(n_frames, self.people), np.zeros(n_frames), tp + fp], axis=1).astype(np.float64)
            out.append(runs)
        return out[0], out[1]
