# @package _global_
# The paper's hull table (its Table 3, +VH vs +PVH, both fused by multiply-and-concatenate) and
# one row beyond it (pvh_min2: the PVH where at least 2 valid views see a voxel), as a sweep that
# combines with any experiment and with seeds:
#   pvhdet fit -m +sweep=hull experiment=ablation_multiviewx seed=0,1,2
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
      fusion: mult_concat
      occupancy: visual_hull,pvh,pvh_min2
