# @package _global_
# The rendered silhouettes degraded by the maskrcnn_like error model (missed people, boundary
# noise, false blobs; pvhdet.data.mask_errors): the CPU configuration's default.
data:
  silhouettes: rendered
  mask_errors: maskrcnn_like
