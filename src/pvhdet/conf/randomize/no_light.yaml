# Domain randomization with every switch on except the light's (the ablation row "light" of README
# "Pixels it has never seen": the base renderer's sun, sky, shadows and exposure).
#   pvhdet fit experiment=transfer_multiviewx randomize@data.synth.randomize=no_light data.root=<its own folder>
defaults:
  - full
  - _self_
light_sun: false
light_sky: false
light_shadows: false
light_exposure: false
