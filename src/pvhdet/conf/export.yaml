# `pvhdet export ckpt_path=<file.ckpt> [format=onnx|openvino|torch] [rig=<dir>]`: the model fixed to one rig
# (sampling plan baked in) as ONNX, OpenVINO IR or a torch.export program, with a parity check against the
# eager checkpoint. ONNX and OpenVINO need the `export` extra (pip install -e ".[export]").
defaults:
  - _self_
  - paths: default
  - hydra: default
task_name: export
ckpt_path: null
format: onnx          # onnx (onnxruntime) | openvino (OpenVINO IR .xml + .bin, fp32) | torch (torch.export .pt2)
rig: null             # folder with dataset.yaml and calibrations/; null: the checkpoint's data folder
rig_format: auto      # the rig's layout: auto | generic | wildtrack | multiviewx
out: null             # the model file; null: <run folder>/pvhdet_<rig name>.onnx|.xml|.pt2
