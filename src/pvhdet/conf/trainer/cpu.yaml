_target_: lightning.pytorch.Trainer
accelerator: cpu
devices: 1
max_epochs: 10
precision: 32-true       # bf16-mixed is about 2x faster on CPUs with AMX
log_every_n_steps: 10
gradient_clip_val: 10.0
deterministic: false
num_sanity_val_steps: 0
default_root_dir: ${paths.output_dir}
