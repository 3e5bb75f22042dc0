# @package _global_
# The renderer's exact silhouettes (synthetic data only): the hull's upper bound.
data:
  silhouettes: rendered
  mask_errors: null
