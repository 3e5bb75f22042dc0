# `pvhdet validate`: validate a checkpoint: ckpt_path=<file.ckpt>. The model, data and trainer groups are those of config.yaml.
defaults:
  - config
  - _self_

task_name: validate
