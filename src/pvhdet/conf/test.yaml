# `pvhdet test`: test a checkpoint: ckpt_path=<file.ckpt> (data.split=all scores every frame of data.root). The model, data and trainer groups are those of config.yaml.
defaults:
  - config
  - _self_

task_name: test
# condition={<name>:<value>}: the checkpoint is a sweep job's (<job>/checkpoints/); also write job.json,
# the trained job's record plus this axis, so that `pvhdet collect` reads this folder as one more job.
condition: null
