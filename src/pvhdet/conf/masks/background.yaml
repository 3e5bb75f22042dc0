# @package _global_
# Online background subtraction (`pvhdet silhouettes source=background`, computed beforehand for
# the training data and every test scene): masks a static rig gets without any weights.
data:
  silhouettes: background
  mask_errors: null
