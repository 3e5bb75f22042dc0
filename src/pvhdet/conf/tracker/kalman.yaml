# Tracking by detection on the ground plane: a constant-velocity Kalman filter per track, Hungarian
# assignment on ground distance (pvhdet.tracking.KalmanTracker; the reasons for the defaults are
# in its docstring, tuned on perturbed real Wildtrack annotations).
_target_: pvhdet.tracking.KalmanTracker
gate_m: 1.0           # no assignment beyond this ground distance
min_hits: 2           # a track is confirmed after this many consecutive hits
max_misses: 4         # and deleted after this many consecutive misses
min_score: 0.4        # detections scoring lower are ignored
accel_std: 0.3        # process noise, m/s^2
measurement_std: 0.1  # detection noise, m
velocity_std: 1.5     # initial velocity uncertainty, m/s
