# @package _global_
# Where the hull helps, silhouette quality: the paper's model with perfect rendered masks and with
# online background subtraction (conf/masks; maskrcnn_like is the default condition, `+sweep=fusion
# fusion=none,mult_concat` in the same folder; see density.yaml for the commands). The baseline
# reads no silhouettes, so it is not rerun per mask source: `pvhdet collect` compares every
# condition of this sweep with the default condition's baseline (collect.yaml: control_ignores).
# masks=background needs the background masks of the training data and of every test scene first:
#   pvhdet fit experiment=evidence_multiviewx trainer.max_epochs=0 test_after_fit=false   # renders them
#   for d in data/synthetic_multiviewx data/synthetic_multiviewx_test_scenes/scene_*; do
#     pvhdet silhouettes source=background data=multiviewx data.root=$d; done
defaults:
  - base
hydra:
  sweeper:
    params:
      occupancy: pvh
      fusion: mult_concat
      +masks: rendered,background
