model_checkpoint:  # the best epoch by validation MODA (left out when there is no validation split)
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  monitor: val/moda
  mode: max
  save_top_k: 1
  filename: "epoch{epoch:03d}-moda{val/moda:.1f}"
  auto_insert_metric_name: false
last_checkpoint:   # last.ckpt at the end of every epoch (the newest checkpoint, overwritten)
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: last
  monitor: null
  save_top_k: 1
  enable_version_counter: false
step_checkpoint:   # a long epoch killed mid-way loses at most this many steps (resume: ckpt_path=last)
  _target_: lightning.pytorch.callbacks.ModelCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: last-step
  every_n_train_steps: 100
  save_top_k: 1
  monitor: null
  enable_version_counter: false
on_exception:
  _target_: lightning.pytorch.callbacks.OnExceptionCheckpoint
  dirpath: ${paths.output_dir}/checkpoints
  filename: crashed
test_results:      # test.txt, gt.txt, frames.txt, metrics.json after every test
  _target_: pvhdet.lit.callbacks.TestResultFiles
  dirpath: ${paths.output_dir}
  requested_precision: ${trainer.precision}   # metrics.json records what ran and why
progress:
  _target_: lightning.pytorch.callbacks.RichProgressBar
lr_monitor:
  _target_: lightning.pytorch.callbacks.LearningRateMonitor
  logging_interval: epoch
figures:
  _target_: pvhdet.lit.callbacks.FigureCallback
  every_n_epochs: 1
  indices: [0]
