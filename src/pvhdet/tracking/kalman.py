"""Constant-velocity Kalman filter of one person on the ground plane.

State ``s = (x, y, vx, vy)``: world metres and metres per second. Between two frames the person
keeps its velocity up to a random acceleration, constant over the interval and of standard
deviation ``accel_std`` (m/s^2) per axis: the discrete white-noise acceleration model. Over
``dt`` seconds, per axis with ``g = (dt^2 / 2, dt)``::

    s' = F s,    F = [[1, dt], [0, 1]]          (position, velocity)
    P' = F P F^T + Q,    Q = accel_std^2 * g g^T

A measurement is the position ``z = (x, y)`` with independent Gaussian noise of standard
deviation ``measurement_std`` (m) per axis.
"""

from __future__ import annotations

import numpy as np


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
        # The per-axis 2 x 2 matrices of the module docstring, applied to x and y alike: with the
        # state ordered (x, y, vx, vy), kron(A, I2) puts A's (position, velocity) blocks in place.
        g = np.array([dt**2 / 2, dt])
        f = np.kron(np.array([[1.0, dt], [0.0, 1.0]]), np.eye(2))  # 4 x 4
        q = self.accel_std**2 * np.kron(np.outer(g, g), np.eye(2))  # 4 x 4
        self.mean = f @ self.mean
        self.cov = f @ self.cov @ f.T + q

    def update(self, xy: np.ndarray) -> None:
        """Condition the belief on a measured position ``xy`` (2,) metres."""
        h = np.eye(2, 4)  # measures x, y
        innovation = np.asarray(xy, dtype=np.float64) - h @ self.mean
        s = h @ self.cov @ h.T + self.measurement_std**2 * np.eye(2)
        gain = np.linalg.solve(s, h @ self.cov).T  # 4 x 2 = P H^T S^-1 (S and P symmetric)
        self.mean = self.mean + gain @ innovation
        cov = (np.eye(4) - gain @ h) @ self.cov
        self.cov = (cov + cov.T) / 2  # keep it symmetric against rounding
