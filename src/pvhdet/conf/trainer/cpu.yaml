# One process on the CPU. Every key the Trainer's launch is steered by is here, so it can be
# overridden without `+`: `trainer.strategy=ddp trainer.devices=2` (Lightning's subprocess launcher).
_target_: lightning.pytorch.Trainer
accelerator: cpu
strategy: auto
devices: 1
num_nodes: 1
max_epochs: 10
max_steps: -1             # > 0: stop after this many optimiser steps (whichever comes first)
precision: 32-true       # the same numbers on every CPU; `auto` = bf16-mixed where the CPU has native bf16 (AMX, AVX512-BF16)
accumulate_grad_batches: 1
gradient_clip_val: 10.0
log_every_n_steps: 10
enable_progress_bar: true
deterministic: false
num_sanity_val_steps: 0
default_root_dir: ${paths.output_dir}
