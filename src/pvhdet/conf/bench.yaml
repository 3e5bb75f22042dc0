# `pvhdet bench [scales=[cpu]] [nz=[4]] [repeats=5] [device=cuda]`: prints tables, writes JSON.
defaults:
  - _self_
  - hydra: default
task_name: bench
device: cpu           # cuda: the GPU set (paper-scale inference and training step)
scales: auto          # auto: [cpu, paper] on a CPU, [paper] on a GPU
nz: [4]
repeats: 5
threads: 2
cases: auto           # auto: every CPU case, or the GPU set; also forward_pvh_compiled (compiles ~1 min),
                      # forward_pvh_mult_add, train_pvh_bf16_ckpt (see pvhdet.perf.cases)
stages: [paper]       # per-stage breakdown with floors at these scales (the first nz)
stage_precisions: [bf16, fp32]
out: null
hydra:
  output_subdir: null
