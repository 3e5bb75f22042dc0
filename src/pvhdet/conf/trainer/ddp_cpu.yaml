# Two CPU processes (gloo) through Lightning's subprocess launcher, the path `trainer=ddp` takes on
# GPUs: checks distributed training and evaluation on a laptop.
defaults:
  - cpu
  - _self_
strategy: ddp
devices: 2
