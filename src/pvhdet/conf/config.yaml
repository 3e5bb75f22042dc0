# The experiment config shared by `pvhdet fit|validate|test|predict` (each has its own primary,
# fit.yaml ..., that sets task_name). Choose parts with group overrides,
# e.g. `pvhdet fit occupancy=none fusion=none` or `pvhdet fit experiment=cpu_synthetic`.
defaults:
  - _self_
  - paths: default
  - grid: default
  - data: synthetic_wildtrack
  - encoder: resnet18
  - lifter: feature_pulling
  - occupancy: pvh
  - fusion: mult_concat
  - decoder: resnet18
  - model: default
  - trainer: cpu
  - callbacks: default
  - logger: csv
  - hydra: default
  - experiment: null
  - debug: null

task_name: ???        # set by the subcommand's primary config (fit.yaml, test.yaml, ...)
seed: 0               # seeds Python, NumPy, torch and the data loaders
ckpt_path: null       # fit: checkpoint to resume ("last" = this run's last.ckpt); test/validate/predict: weights
test_after_fit: true  # fit ends with `test` on the best checkpoint, writing metrics.json
out: null             # predict: where detections are written (default: the run's output folder)
norm_stats: running   # test/validate/predict/track: the encoder's BatchNorm statistics, running (training's) | frame (each
                      # frame's own views': for cameras unlike the training data; README "Pixels it has never seen")
ensemble: null        # test/validate/predict/track: more checkpoints (same grid and input size) run with ckpt_path's as one
                      # detector, their heatmap probabilities and offsets averaged, e.g. ensemble=[runs/b/last.ckpt]
decode: null          # test/validate/predict/track: the checkpoint's heatmap decoding overridden, e.g. decode={threshold: 0.3}
                      # (keys k, threshold, nms_kernel; null: the checkpoint's own; model.decode only applies when training)
