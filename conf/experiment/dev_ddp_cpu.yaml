# @package _global_
# Developer check of distributed training on a laptop: the smoke run on 2 CPU processes through
# Lightning's subprocess launcher (`pvhdet fit experiment=dev_ddp_cpu`), the path GPUs take.
defaults:
  - smoke
  - override /trainer: ddp_cpu

data:
  synth: {frames: 30}
