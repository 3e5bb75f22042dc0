# `pvhdet collect <sweep dir> [references=[fusion=none]] [out=<dir>]`: a sweep's jobs as tables with seed statistics
defaults:
  - _self_
  - hydra: default
task_name: collect
dir: ???              # the multirun folder (hydra.sweep.dir), or a folder of committed job files; or the bare first argument
references: null      # rows the Δ MODA columns compare to, [key=value[,key=value]]; default [fusion=none, "fusion=mult_concat,occupancy=pvh"]
resamples: 2000       # bootstrap draws of each interval
block_frames: 10      # the seeds + frames interval draws test frames in blocks of this many consecutive frames of one scene
contrast: null        # the conditions table: treatment minus control under each value of the other swept axes; default
                      # {treatment: "fusion=mult_concat,occupancy=pvh", control: fusion=none, control_ignores: [masks, test_masks]}
                      # (control_ignores: axes that do not change the control; a baseline reads no silhouettes)
out: null             # where results.md/json/png go; default: dir (elsewhere: the jobs' result files are copied to <out>/jobs/)
hydra:
  output_subdir: null
