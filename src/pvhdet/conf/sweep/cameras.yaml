# @package _global_
# Where the hull helps, cameras: the baseline and the paper's model on half of the rig's cameras
# and on two of them (conf/cameras; all cameras is the default condition, `+sweep=fusion
# fusion=none,mult_concat` in the same folder; see density.yaml for the commands).
defaults:
  - base
hydra:
  sweeper:
    params:
      occupancy: pvh
      fusion: none,mult_concat
      +cameras: half,two
