# The floor (pvhdet.tracking.NearestNeighbourTracker): no motion model, each track where its last
# detection was, the Hungarian method on ground distance.
_target_: pvhdet.tracking.NearestNeighbourTracker
gate_m: 1.0           # no assignment beyond this ground distance, m
min_hits: 2           # a track gets an id after this many consecutive hits
max_misses: 4         # and is deleted after this many consecutive misses
min_score: 0.4        # detections scoring lower are ignored
