# Run folders: outputs/<subcommand>/<date_time>; multirun jobs: multirun/<subcommand>/<date_time>/<job number>
# (each job's .hydra/overrides.yaml and config.yaml say what it ran; `pvhdet collect` reads .hydra/hydra.yaml).
run:
  dir: outputs/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: multirun/${task_name}/${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
