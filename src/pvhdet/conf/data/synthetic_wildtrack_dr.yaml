# The synthetic Wildtrack rig with every domain randomization component on (README "Domain
# randomization") and simulated walkers instead of the real annotated people (24 a frame, the
# real annotations' mean of 23.8), so that each rendered scene has walkers of its own. For
# training a detector that should transfer to real Wildtrack pixels.
defaults:
  - synthetic_wildtrack
  - /randomize@synth.randomize: full
  - _self_
root: ${paths.data_dir}/synthetic_wildtrack_dr
synth: {num_people: 24}
