# Probabilistic visual hull (the paper): the product of the blurred binary silhouette samples
# inside the visual hull, 0 elsewhere. Same silhouette settings as visual_hull.
defaults:
  - visual_hull
  - _self_
_target_: pvhdet.models.occupancy.ProbabilisticVisualHull
