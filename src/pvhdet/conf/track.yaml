# `pvhdet track detections=<detections.csv> [frame_rate=<n>]`: track an existing file (no dataset
# is read unless named: add data=... data.root=<dir> to score the tracks against its identities);
# `pvhdet track ckpt_path=<file.ckpt> [data=... data.root=...]`: predict every frame, then track.
# Writes tracks.csv, tracks.json and, where the data has identities, track_metrics.json.
defaults:
  - config
  - tracker: offline
  - _self_

task_name: track
detections: null      # a detections.csv of `pvhdet predict` (frames.txt beside it lists empty frames, frame_rate.txt its rate)
frame_rate: null      # frame numbers per second; null: frame_rate.txt beside the file, else the named dataset's layout
threshold_m: 1.0      # MOT match distance (EarlyBird / TrackTacular: 1 m)
