# @package _global_
# Where the hull helps, crowd density: the baseline and the paper's model (Mult & Concat PVH) with
# 20 and 80 walkers, trained and tested at that density (the test scenes follow data.synth).
# With the default condition (40 walkers: `+sweep=fusion fusion=none,mult_concat`) in one folder:
#   pvhdet fit -m +sweep=fusion fusion=none,mult_concat experiment=evidence_multiviewx seed=0,1,2,3,4 hydra.sweep.dir=<dir>
#   pvhdet fit -m +sweep=density experiment=evidence_multiviewx seed=0,1,2,3,4 hydra.sweep.dir=<dir>
#   pvhdet collect <dir>          # the conditions table: PVH - baseline per condition
# Each density renders its own training data and test scenes (data.root below).
defaults:
  - base
data:
  root: ${paths.data_dir}/synthetic_multiviewx_${data.synth.num_people}people
hydra:
  sweeper:
    params:
      occupancy: pvh
      fusion: none,mult_concat
      data.synth.num_people: 20,80
