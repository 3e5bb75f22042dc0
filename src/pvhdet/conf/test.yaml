# `pvhdet test`: test a checkpoint: ckpt_path=<file.ckpt> (data.split=all scores every frame of data.root). The model, data and trainer groups are those of config.yaml.
defaults:
  - config
  - _self_

task_name: test
