# @package _global_
# Two opposite cameras of the MultiviewX rig: C2 (south-west corner) and C4 (north-east corner),
# looking at each other across the area.
data:
  views: [1, 3]
