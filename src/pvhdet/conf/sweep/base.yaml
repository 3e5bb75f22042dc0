# @package _global_
# What every sweep shares (each sweep file inherits it and adds its sweeper params): a multirun
# whose jobs are named by their overrides, so sweeps can share a folder (their common jobs run
# once) and a rerun into it skips finished jobs (pvhdet.commands.jobs) and resumes interrupted
# ones. The keys left out of the names are those that do not change a result (NOT_RESULTS there).
hydra:
  mode: MULTIRUN
  sweep:
    subdir: ${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [sweep, paths.data_dir, data.num_workers, trainer.enable_progress_bar, callbacks.progress]
