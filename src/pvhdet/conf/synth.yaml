# `pvhdet synth rig=<wildtrack|multiviewx|ring|random|<rig folder>> out=<dir> frames=<n> image_scale=<s> seed=<k> [random_area=<rig>] [randomize=full]`
defaults:
  - _self_
  - paths: default
  - hydra: default
  - randomize: none   # domain randomization: none | full, then per switch, e.g. randomize.camera_jpeg=false
task_name: synth
rig: wildtrack        # wildtrack | multiviewx | ring | random (drawn from seed) | a folder with dataset.yaml + calibrations/
out: null             # default: ${paths.data_dir}/synthetic_<rig> (a folder: its name; random: random_<seed>)
frames: null          # default: the rig's (wildtrack 400, multiviewx 400, ring, random and folders 60)
image_scale: 0.25     # images at this scale of the rig's calibration size
seed: 0               # the scene's (and rig=random's cameras')
num_people: null      # simulated walkers (default multiviewx 40, the others 10; wildtrack: its real annotated people unless given)
ring_cameras: 4       # camera count of rig=ring and rig=random
random_area: null     # rig=random: the rig (or rig folder) whose ground area and positionID grid the cameras look at (null: a 12 x 12 m square)
workers: 2
overwrite: false      # never replace a different dataset unless asked
hydra:
  output_subdir: null
