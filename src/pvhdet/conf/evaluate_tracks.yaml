# `pvhdet evaluate-tracks pred=<tracks.csv> gt=<dataset root | ground-truth tracks.csv> [format=auto] [frames=<frames.txt>] [json=<out.json>]`
defaults:
  - _self_
  - hydra: default
task_name: evaluate-tracks
pred: ???
gt: ???               # a dataset root (its annotations' personIDs are the identities) or a tracks.csv of the true tracks
format: auto          # of a dataset root: wildtrack | multiviewx | generic | auto (from what the root holds)
frames: null          # the frames to score (default: the annotated frames the tracks span)
threshold_m: 1.0      # EarlyBird / TrackTacular: 1 m
json: null
hydra:
  output_subdir: null
