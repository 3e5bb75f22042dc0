# @package _global_
# Half of the MultiviewX rig's 6 cameras: C2, C4, C6 (south-west, north-east, west), which hold `two`.
data:
  views: [1, 3, 5]
