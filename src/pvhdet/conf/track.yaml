# `pvhdet track ckpt_path=<file.ckpt> [data=... data.root=...]`: predict every frame, then track;
# `pvhdet track detections=<detections.csv> data=... data.root=...`: track an existing file.
# Writes tracks.csv, tracks.json and, where the data has identities, track_metrics.json.
defaults:
  - config
  - tracker: kalman
  - _self_

task_name: track
detections: null      # a detections.csv of `pvhdet predict` (its frames.txt beside it lists empty frames)
frame_rate: null      # frame numbers per second; null: the dataset layout's (Wildtrack 10, MultiviewX 2)
threshold_m: 1.0      # MOT match distance (EarlyBird / TrackTacular: 1 m)
