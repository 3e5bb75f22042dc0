defaults:
  - cpu
  - _self_
accelerator: gpu
precision: auto           # bf16-mixed on GPUs with native bf16, else 32-true (pvhdet.hardware)
