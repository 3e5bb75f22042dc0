# `pvhdet fit`: train (resume with ckpt_path=last), then test. The model, data and trainer groups are those of config.yaml.
defaults:
  - config
  - _self_

task_name: fit
