# Binary visual hull from the silhouettes (the paper's Table 3, "+VH").
_target_: pvhdet.models.occupancy.VisualHull
blur_sigma: 1.0   # Gaussian blur (input pixels) before downsampling to the feature size
