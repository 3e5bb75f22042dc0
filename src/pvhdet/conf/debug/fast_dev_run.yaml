# @package _global_
# One batch of train/val/test to check a configuration end to end.
trainer:
  fast_dev_run: true
test_after_fit: false
