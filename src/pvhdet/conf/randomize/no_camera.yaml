# Domain randomization with every switch on except the camera's (the ablation row "camera" of README
# "Pixels it has never seen": clean images: no sensor noise, blur, JPEG, white balance or vignetting).
#   pvhdet fit experiment=transfer_multiviewx randomize@data.synth.randomize=no_camera data.root=<its own folder>
defaults:
  - full
  - _self_
camera_noise: false
camera_blur: false
camera_jpeg: false
camera_white_balance: false
camera_vignetting: false
