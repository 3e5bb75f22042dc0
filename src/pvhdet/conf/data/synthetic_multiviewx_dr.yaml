# The synthetic MultiviewX rig with every domain randomization component on (README "Domain
# randomization"), for training a detector that should transfer to realistic renders. Ablate one
# component with e.g. data.synth.randomize.people_patterns=false data.root=<its own folder>.
defaults:
  - synthetic_multiviewx
  - /randomize@synth.randomize: full
  - _self_
root: ${paths.data_dir}/synthetic_multiviewx_dr
