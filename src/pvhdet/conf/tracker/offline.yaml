# Offline tracking (`pvhdet track`'s default; pvhdet.tracking.OfflineTracker): every frame at
# once. Kalman tracklets kept where a forward and a backward pass agree, linked across gaps by one
# global assignment on a motion-consistent cost, smoothed (Rauch-Tung-Striebel) with the gaps
# filled. The reasons for the defaults are in the class docstring.
_target_: pvhdet.tracking.OfflineTracker
min_score: 0.4        # detections scoring lower are ignored
gate: 16.0            # tracklets: squared Mahalanobis gate (chi-square, 2 dof)
gate_m: 1.5           # and at most this ground distance, m
max_coast_frames: 3   # a tracklet coasts through this many missed frames
max_gap_frames: 8     # linking bridges at most this many missing frames
link_gate: 50.0       # squared Mahalanobis gate of a link, position and velocity (4 dof; loose: annotated motion is heavy-tailed)
link_gate_m: 2.5      # the two sides' positions, moved to the middle of the gap, at most this far apart, m
link_nu: 30.0         # degrees of freedom of the link cost's Student t likelihood (heavy-tailed motion; large: Gaussian)
link_cost: 20.0       # a link is made only where its cost (negative log-likelihood) is lower
gap_cost: 2.3         # added to a link's cost per missing frame (-ln 0.1: a 10 % miss rate)
min_tracklet: 2       # shorter tracklets are dropped before linking (isolated false positives)
min_detections: 2     # a track needs this many detections
attach_frames: 4      # a dropped short tracklet's detection joins a track up to this many frames beyond its ends
attach_m: 0.75        # and within this distance of its smoothed (extrapolated) position, where the track has none, m
accel_std: 0.3        # process noise, m/s^2
measurement_std: 0.1  # detection noise, m
velocity_std: 1.5     # a new tracklet's velocity uncertainty, m/s
