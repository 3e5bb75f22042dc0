# `pvhdet data-check data=<wildtrack|multiviewx|generic> data.root=<dir>`
defaults:
  - _self_
  - paths: default
  - grid: default
  - data: wildtrack
  - hydra: default
task_name: data-check
hydra:
  output_subdir: null
