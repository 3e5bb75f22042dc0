# `pvhdet synth rig=<wildtrack|multiviewx|ring> out=<dir> frames=<n> image_scale=<s> seed=<k>`
defaults:
  - _self_
  - paths: default
  - hydra: default
task_name: synth
rig: wildtrack
out: ${paths.data_dir}/synthetic_${rig}
frames: null          # default: the rig's (wildtrack 400, multiviewx 400, ring 60)
image_scale: 0.25     # images at this scale of the calibration's 1080 x 1920
seed: 0
num_people: null      # multiviewx/ring walkers (default 40 / 10)
ring_cameras: 4
workers: 2
overwrite: false      # never replace a different dataset unless asked
hydra:
  output_subdir: null
