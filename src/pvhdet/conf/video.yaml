# `pvhdet video ckpt_path=<file.ckpt> rig=<dir> videos=<dir>|[<C1.mp4>, ...]`: detections, tracks
# and a BEV video of a trained model on a calibrated rig's synchronized cameras (README "Run it on
# your own cameras"). Writes into the run folder, or `out=<dir>`.
defaults:
  - _self_
  - paths: default
  - tracker: online
  - hydra: default
task_name: video
ckpt_path: null
runtime: eager        # the model's runtime: eager (torch) | openvino | onnx (exported into the run folder at the start,
                      # about a minute, then run in fp32; the `export` extra; they pay at full resolution, not at 144 x 256: README Benchmarks)
norm_stats: running   # the encoder's BatchNorm statistics: running (training's) | frame (each frame's own views')
decode: null          # the checkpoint's heatmap decoding overridden, e.g. decode={threshold: 0.3} (keys k, threshold, nms_kernel)
rig: null             # folder with dataset.yaml (depth_sign 1 or -1) and calibrations/
rig_format: auto      # the rig's layout: auto | generic | wildtrack | multiviewx
videos: null          # a folder with C1.mp4 ... (or C1/ image folders, or <camera name>.mp4), or a list
frame_rate: null      # frames per second; null: the videos' own (image folders: dataset.yaml's frame_rate)
max_frames: null      # stop after this many frames
read_ahead: 4         # each camera decoded, undistorted and segmented by its own thread, up to this many frames
                      # ahead of the model (0: all in the loop's thread, one step after another)
silhouettes: background  # the PVH's masks: background (online, below), or a source stored in the rig folder
background:           # the online subtractor of the PVH's silhouettes (OnlineBackgroundSubtractor options)
  max_width: 480      # it runs at most this many pixels wide
  plates: null        # a folder with one image of the empty scene per camera (C1.png or <camera>.png): the subtractor
                      # starts from it, so people present from the first frame are segmented too (null: warm-up below)
  warmup_frames: 30   # without plates: learn the background first from this many frames spread over each video
                      # (a look-ahead; 0: truly online, the first frame starts the model and its people are background)
bev_video: true       # write bev.mp4
views: true           # and tile the camera views beside the map
progress: true
out: null
