# `pvhdet power [<pilot sweep dir>] [assume={seed: .., frame: .., residual: ..}]`:
# seeds and test frames for a MODA difference interval of half-width <= half_width, and its compute
defaults:
  - _self_
  - hydra: default
task_name: power
dir: null             # a pilot sweep (or committed job files) holding treatment and control jobs with >= 2 seeds each
treatment: fusion=mult_concat,occupancy=pvh
control: fusion=none
condition: null       # the condition of both, e.g. {cameras:half} or '"cameras=half"' (null: the default condition, without the sweep's other axes)
block_frames: 10      # the design effect is estimated over blocks of this many consecutive frames of one scene
assume: null          # without a pilot: {seed: , frame: , residual: } in MODA points² (per-frame terms at block_frames) (pvhdet.metrics.power)
half_width: 0.5       # target 95 % half-width, MODA points
z: 1.959964
seeds: 5              # the seed count asked about (marked in the table)
seeds_range: [2, 20]
frames_per_scene: 40  # test frames come in whole scenes of this many frames
rows: 2               # configurations trained per seed (the baseline and the paper's model)
train_min: null       # minutes to train one job (its test not included)
test_s_per_frame: null  # seconds to test one frame
out: null             # where power.md / power.json go (null: printed only)
hydra:
  output_subdir: null
