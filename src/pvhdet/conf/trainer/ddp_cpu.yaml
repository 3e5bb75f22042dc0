# Two CPU processes with gloo: checks distributed training/evaluation on a laptop.
defaults:
  - cpu
  - _self_
strategy: ddp_spawn
devices: 2
