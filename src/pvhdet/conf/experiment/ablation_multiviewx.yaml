# @package _global_
# The paper's ablations (its Tables 2 and 3) at CPU scale: the CPU configuration (cpu_synthetic)
# on the synthetic MultiviewX rig: its 6 real calibrations, 40 walkers in its 16 m x 25 m area
# (MultiviewX's crowd density), 400 frames split 360 train / 40 test as MultiviewX is. All 360
# training frames are trained on (no validation split), so each job tests its last checkpoint.
# One job: about 6 minutes on 2 cores. With the sweeps (conf/sweep/) and seeds:
#   pvhdet fit -m +sweep=fusion experiment=ablation_multiviewx seed=0,1,2 hydra.sweep.dir=<dir>
#   pvhdet fit -m +sweep=hull experiment=ablation_multiviewx seed=0,1,2 hydra.sweep.dir=<dir>
#   pvhdet collect <dir>
defaults:
  - cpu_synthetic
  - override /data: synthetic_multiviewx

data:
  val_fraction: 0.0
