# Several GPUs / nodes: `trainer.devices=4 trainer.num_nodes=2`. Lightning's launcher starts the
# other ranks of a node itself (`pvhdet fit trainer=ddp ...`); under SLURM (`srun pvhdet fit ...`)
# or torchrun (`torchrun --nproc_per_node=4 -m pvhdet fit ...`) the launcher starts every rank.
defaults:
  - gpu
  - _self_
strategy: ddp
devices: -1
