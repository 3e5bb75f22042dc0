# The synthetic MultiviewX rig with test scenes of its own (pvhdet.simulator.held_out): trained on
# the first 360 frames of the seed-0 clip, as synthetic_multiviewx's holdout split is (max_frames;
# its last 40 go unused), tested on 10 scenes of 40 frames (20 s at 2 frames/s each: 400 frames,
# 16,000 people at 40 a frame) rendered like it from other scene seeds, so with other walkers,
# paths, occluders and lighting, under ${data.root}_test_scenes/scene_<seed>. The scenes follow
# the synth node (rig, image scale, crowd size), so a sweep over data.synth.num_people tests each
# density on scenes of that density. test_folders are the 10 scenes (folder 0 is the training clip).
defaults:
  - synthetic_multiviewx
  - _self_
split: folders
test_folders: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
max_frames: 360
synth:
  _target_: pvhdet.simulator.held_out.HeldOutScenes
  num_people: 40
  test_seeds: [1001, 1002, 1003, 1004, 1005, 1006, 1007, 1008, 1009, 1010]
  test_frames: 40
