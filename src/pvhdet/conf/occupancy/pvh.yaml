# Probabilistic visual hull: product of the silhouette samples inside the hull (the paper).
_target_: pvhdet.models.occupancy.ProbabilisticVisualHull
blur_sigma: 1.0
