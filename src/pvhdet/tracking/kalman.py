"""Constant-velocity Kalman filter of one person on the ground plane, and its RTS smoother.

State ``s = (x, y, vx, vy)``: world metres and metres per second. Between two frames the person
keeps its velocity up to a random acceleration, constant over the interval and of standard
deviation ``accel_std`` (m/s^2) per axis: the discrete white-noise acceleration model. Over
``dt`` seconds, per axis with ``g = (dt^2 / 2, dt)``::

    s' = F s,    F = [[1, dt], [0, 1]]          (position, velocity)
    P' = F P F^T + Q,    Q = accel_std^2 * g g^T

A measurement is the position ``z = (x, y)`` with independent Gaussian noise of standard
deviation ``measurement_std`` (m) per axis. :func:`rts_smooth` runs the filter forward over a
whole track, then the Rauch-Tung-Striebel recursion backward: every state conditioned on every
measurement of the track, past and future, and the states at frames without a measurement
filled in between.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

H = np.eye(2, 4)  # the measurement picks x, y out of the state


def transition(dt: float, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, Q) of the module docstring over ``dt`` seconds, both 4 x 4 in the state order."""
    # The per-axis 2 x 2 matrices, applied to x and y alike: with the state ordered
    # (x, y, vx, vy), x's (position, velocity) are entries 0, 2 and y's 1, 3.
    f = np.eye(4)
    f[0, 2] = f[1, 3] = dt
    g = np.array([dt**2 / 2, dt])
    q = np.zeros((4, 4))
    q[0::2, 0::2] = q[1::2, 1::2] = accel_std**2 * np.outer(g, g)
    return f, q


def batch_transition(dt: np.ndarray, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, Q) of :func:`transition` for each of ``dt`` (K,) seconds: K x 4 x 4 each."""
    dt = np.asarray(dt, dtype=np.float64).reshape(-1)
    f = np.tile(np.eye(4), (len(dt), 1, 1))
    f[:, 0, 2] = f[:, 1, 3] = dt
    g = np.stack([dt**2 / 2, dt], axis=1)  # K x 2
    q = accel_std**2 * np.einsum("ki,kj,ab->kiajb", g, g, np.eye(2)).reshape(len(dt), 4, 4)
    return f, q


class ConstantVelocityKalman:
    """The Gaussian belief (``mean``, ``cov``) about one person's state, predicted and updated in place.

    A new filter starts at the first measured position with zero velocity; the position variance
    is the measurement variance and the velocity variance ``velocity_std^2`` (m/s)^2, independent.
    """

    def __init__(self, xy: np.ndarray, accel_std: float, measurement_std: float, velocity_std: float) -> None:
        self.accel_std = accel_std
        self.measurement_std = measurement_std
        self.mean = np.array([xy[0], xy[1], 0.0, 0.0], dtype=np.float64)  # 4: x, y (m), vx, vy (m/s)
        self.cov = np.diag([measurement_std**2] * 2 + [velocity_std**2] * 2)  # 4 x 4

    @property
    def xy(self) -> np.ndarray:
        """The mean position, (2,) metres."""
        return self.mean[:2].copy()

    def predict(self, dt: float) -> None:
        """Move the belief ``dt`` seconds forward (``dt >= 0``)."""
        f, q = transition(dt, self.accel_std)
        self.mean = f @ self.mean
        self.cov = f @ self.cov @ f.T + q

    def innovation_cov(self) -> np.ndarray:
        """S = H P H^T + R (2 x 2, m^2): the covariance of the next measured position."""
        return H @ self.cov @ H.T + self.measurement_std**2 * np.eye(2)

    def surprise(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(squared Mahalanobis distance, negative log-likelihood) of measured positions ``xy``
        (D x 2 metres), each (D,): ``d2 = v^T S^-1 v`` with ``v = xy - H mean``, and
        ``d2 + ln det S`` (the NLL up to a constant, which compares tracks of different certainty)."""
        s = self.innovation_cov()
        v = np.asarray(xy, dtype=np.float64).reshape(-1, 2) - self.mean[:2]  # D x 2
        d2 = np.einsum("di,ij,dj->d", v, np.linalg.inv(s), v)
        return d2, d2 + np.log(np.linalg.det(s))

    def update(self, xy: np.ndarray) -> None:
        """Condition the belief on a measured position ``xy`` (2,) metres."""
        innovation = np.asarray(xy, dtype=np.float64) - H @ self.mean
        s = self.innovation_cov()
        gain = np.linalg.solve(s, H @ self.cov).T  # 4 x 2 = P H^T S^-1 (S and P symmetric)
        self.mean = self.mean + gain @ innovation
        cov = (np.eye(4) - gain @ H) @ self.cov
        self.cov = (cov + cov.T) / 2  # keep it symmetric against rounding


def rts_smooth(times_s: np.ndarray, xy: np.ndarray, accel_std: float, measurement_std: float, velocity_std: float) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed states of one track: (T x 4 means, T x 4 x 4 covariances) at ``times_s`` (T,
    strictly increasing seconds), given measured positions ``xy`` (T x 2 metres, a NaN row where
    the track has no measurement; the first row must be measured).

    Forward: the filter of :class:`ConstantVelocityKalman` started at the first measurement,
    predicted to each time and updated where measured. Backward (Rauch-Tung-Striebel), from the
    last time: ``C_k = P_k F^T P'_{k+1}^-1``, ``m_k += C_k (m_{k+1} - m'_{k+1})``,
    ``P_k += C_k (P_{k+1} - P'_{k+1}) C_k^T``, with ``'`` the forward prediction.
    """
    times_s = np.asarray(times_s, dtype=np.float64)
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    if len(times_s) != len(xy) or not len(xy) or np.isnan(xy[0]).any() or (np.diff(times_s) <= 0).any():
        raise ValueError("rts_smooth needs T increasing times and T x 2 positions, the first one measured")
    n = len(times_s)
    kf = ConstantVelocityKalman(xy[0], accel_std, measurement_std, velocity_std)
    means, covs = np.zeros((n, 4)), np.zeros((n, 4, 4))  # filtered
    pred_means, pred_covs, fs = np.zeros((n, 4)), np.zeros((n, 4, 4)), np.zeros((n, 4, 4))  # forward predictions into k
    means[0], covs[0], pred_means[0], pred_covs[0], fs[0] = kf.mean, kf.cov, kf.mean, kf.cov, np.eye(4)
    for k in range(1, n):
        fs[k] = transition(times_s[k] - times_s[k - 1], accel_std)[0]
        kf.predict(times_s[k] - times_s[k - 1])
        pred_means[k], pred_covs[k] = kf.mean, kf.cov
        if not np.isnan(xy[k]).any():
            kf.update(xy[k])
        means[k], covs[k] = kf.mean, kf.cov
    for k in range(n - 2, -1, -1):
        gain = np.linalg.solve(pred_covs[k + 1], fs[k + 1] @ covs[k]).T  # P_k F^T P'^-1 (P' symmetric)
        means[k] = means[k] + gain @ (means[k + 1] - pred_means[k + 1])
        cov = covs[k] + gain @ (covs[k + 1] - pred_covs[k + 1]) @ gain.T
        covs[k] = (cov + cov.T) / 2
    return means, covs


@dataclass(frozen=True)
class MotionModel:
    """The three noise levels of the constant-velocity model that every filter of a tracker shares:
    ``accel_std`` (m/s^2), ``measurement_std`` (m) and a new filter's ``velocity_std`` (m/s)."""

    accel_std: float
    measurement_std: float
    velocity_std: float

    def __post_init__(self) -> None:
        if not (self.accel_std > 0 and self.measurement_std > 0 and self.velocity_std > 0):
            raise ValueError("accel_std, measurement_std and velocity_std must be > 0")

    def filter(self, xy: np.ndarray) -> ConstantVelocityKalman:
        """A new filter at the measured position ``xy`` (2,) metres."""
        return ConstantVelocityKalman(xy, self.accel_std, self.measurement_std, self.velocity_std)

    def smooth(self, times_s: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`rts_smooth` of one track under this model."""
        return rts_smooth(times_s, xy, self.accel_std, self.measurement_std, self.velocity_std)
