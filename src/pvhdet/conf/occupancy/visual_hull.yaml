# Binary visual hull from the silhouettes (the paper's Table 3, "+VH"): 1 inside every valid
# view's silhouette cone.
_target_: pvhdet.models.occupancy.VisualHull
mask_threshold: 0.5   # silhouettes are binarised (> 0.5, Mask R-CNN's rule) before anything else
blur_sigma: 1.0       # then a Gaussian blur (input pixels) against aliasing, then the downsampling
min_views: 1          # a voxel needs at least this many valid views to be in the hull (1: the paper)
