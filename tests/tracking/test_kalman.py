"""The constant-velocity Kalman filter and its RTS smoother (pvhdet.tracking.kalman), by hand."""

from __future__ import annotations

import numpy as np

from pvhdet.tracking import ConstantVelocityKalman, rts_smooth


def test_kalman_predict_hand_worked():
    kf = ConstantVelocityKalman(np.array([1.0, 2.0]), accel_std=2.0, measurement_std=0.1, velocity_std=1.5)
    kf.mean[2:] = (0.5, -1.0)
    kf.predict(2.0)
    # mean: (1 + 2 * 0.5, 2 + 2 * -1, 0.5, -1)
    np.testing.assert_allclose(kf.mean, [2.0, 0.0, 0.5, -1.0])
    # per axis, P = diag(0.01, 2.25), q = accel_std^2 = 4, dt = 2:
    # Pxx = 0.01 + dt^2 * 2.25 + q * dt^4 / 4 = 0.01 + 9 + 16 = 25.01
    # Pxv = dt * 2.25 + q * dt^3 / 2 = 4.5 + 16 = 20.5;  Pvv = 2.25 + q * dt^2 = 18.25
    expected = np.array([[25.01, 0, 20.5, 0], [0, 25.01, 0, 20.5], [20.5, 0, 18.25, 0], [0, 20.5, 0, 18.25]])
    np.testing.assert_allclose(kf.cov, expected)


def test_kalman_update_hand_worked():
    kf = ConstantVelocityKalman(np.array([0.0, 0.0]), accel_std=1.0, measurement_std=0.1, velocity_std=1.5)
    kf.update(np.array([1.0, 0.0]))
    # P = diag(0.01, 0.01, 2.25, 2.25), R = 0.01: position gain 0.01 / (0.01 + 0.01) = 0.5, velocity
    # gain 0 (no position-velocity covariance yet); posterior position variance (1 - 0.5) * 0.01.
    np.testing.assert_allclose(kf.mean, [0.5, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(np.diag(kf.cov), [0.005, 0.005, 2.25, 2.25])


def test_rts_smoother_fills_a_gap_on_the_line_and_beats_the_filter():
    # A walk at (1, 0.5) m/s seen every 0.5 s with 10 cm noise, frames 10-12 missing. The
    # smoothed positions (every measurement, before and after) are nearer the truth than the
    # filtered ones (measurements before only), and the gap is filled near the line.
    rng = np.random.default_rng(3)
    times = np.arange(40) * 0.5
    truth = np.stack([times * 1.0, times * 0.5], axis=1)
    measured = truth + rng.normal(0, 0.1, truth.shape)
    measured[10:13] = np.nan
    smoothed, covs = rts_smooth(times, measured, accel_std=0.3, measurement_std=0.1, velocity_std=1.5)
    kf, filtered = ConstantVelocityKalman(measured[0], 0.3, 0.1, 1.5), [measured[0]]
    for k in range(1, len(times)):
        kf.predict(0.5)
        if not np.isnan(measured[k]).any():
            kf.update(measured[k])
        filtered.append(kf.xy)
    smooth_err = np.linalg.norm(smoothed[:, :2] - truth, axis=1)
    filter_err = np.linalg.norm(np.array(filtered) - truth, axis=1)
    assert smooth_err.mean() < 0.7 * filter_err.mean()
    assert smooth_err[10:13].max() < 0.2  # the noise is 0.14 m per detection
    np.testing.assert_allclose(smoothed[20, 2:], [1.0, 0.5], atol=0.1)  # the velocity, m/s
    assert covs[11, 0, 0] > covs[20, 0, 0]  # less certain inside the gap
