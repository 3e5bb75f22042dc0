# @package _global_
# Every camera of the rig (the default; the evidence sweeps' reference condition).
data:
  views: null
