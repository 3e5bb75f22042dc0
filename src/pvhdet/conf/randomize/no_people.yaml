# Domain randomization with every switch on except the people's (the ablation row "people" of README
# "Pixels it has never seen": every person drawn as by the base renderer).
#   pvhdet fit experiment=transfer_multiviewx randomize@data.synth.randomize=no_people data.root=<its own folder>
defaults:
  - full
  - _self_
people_shape: false
people_colours: false
people_patterns: false
people_accessories: false
people_gait: false
people_postures: false
