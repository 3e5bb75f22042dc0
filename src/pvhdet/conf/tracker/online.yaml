# Online tracking by detection (`pvhdet video`'s default; pvhdet.tracking.OnlineTracker): a
# constant-velocity Kalman filter per track, each gated by its own covariance (Mahalanobis), the
# Hungarian method on ground distance, ByteTrack's two stages by score. The reasons for the
# defaults are in the class docstring (tuned on perturbed real Wildtrack annotations).
_target_: pvhdet.tracking.OnlineTracker
gate: 16.0            # squared Mahalanobis gate (chi-square, 2 dof) of a detection under a track's prediction
gate_m: 1.5           # and at most this ground distance, m
min_hits: 2           # a track is confirmed (gets an id) after this many consecutive hits
max_misses: 4         # and deleted after this many consecutive misses
min_score: 0.4        # detections scoring lower are ignored
high_score: 0.5       # detections scoring lower only extend confirmed tracks (ByteTrack's second stage)
fill_gaps: true       # a track found again returns points for the frames it missed (interpolated)
handover_m: 2.0       # a new track confirmed within this of a track coasting since its birth takes that id, m (0: off)
accel_std: 0.3        # process noise, m/s^2
measurement_std: 0.1  # detection noise, m
velocity_std: 1.5     # a new track's velocity uncertainty, m/s
