# Domain randomization with every switch on except the scene's (the ablation row "scene" of README
# "Pixels it has never seen": the base renderer's ground, facades, buildings and objects).
#   pvhdet fit experiment=transfer_multiviewx randomize@data.synth.randomize=no_scene data.root=<its own folder>
defaults:
  - full
  - _self_
scene_textures: false
scene_objects: false
scene_buildings: false
