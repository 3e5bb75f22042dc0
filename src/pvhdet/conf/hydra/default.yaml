run:
  dir: outputs/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: multirun/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}_${hydra.job.override_dirname}
job:
  chdir: false
  config:
    override_dirname:
      exclude_keys: [experiment, paths.data_dir, hydra.run.dir, hydra.sweep.dir, task_name]
