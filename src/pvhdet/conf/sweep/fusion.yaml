# @package _global_
# The paper's fusion table (its Table 2): the baseline and the four ways to fuse the PVH with the
# feature volume, as a sweep that combines with any experiment and with seeds:
#   pvhdet fit -m +sweep=fusion experiment=ablation_multiviewx seed=0,1,2
# Jobs are named by their overrides, so the fusion and hull sweeps can share one folder
# (hydra.sweep.dir=<dir>; their common row, Mult & Concat PVH, runs once), and a rerun into it
# skips finished jobs and resumes interrupted ones. Then: pvhdet collect <dir>.
hydra:
  mode: MULTIRUN
  sweep:
    subdir: ${hydra.job.override_dirname}   # a job's folder is named by its overrides, so sweeps can share a folder
  job:
    config:
      override_dirname:
        exclude_keys: [sweep, paths.data_dir, data.num_workers, trainer.enable_progress_bar, callbacks.progress]  # not results
  sweeper:
    params:
      occupancy: pvh
      fusion: none,concat,mult,mult_add,mult_concat
