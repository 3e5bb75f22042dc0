# A few minutes: 40 frames, small input, 2 epochs. For tests and impatient users.
name: quick
experiment: cpu_demo
overrides:
  - data.root=${paths.data_dir}/synthetic_wildtrack_quick
  - data.synth.frames=40
  - data.input_size=[96,160]
  - data.num_workers=0
  - trainer.max_epochs=2
