# Several GPUs / nodes: `trainer.devices=4 trainer.num_nodes=2`; launch with SLURM (srun) or torchrun.
defaults:
  - gpu
  - _self_
strategy: ddp
devices: -1
num_nodes: 1
