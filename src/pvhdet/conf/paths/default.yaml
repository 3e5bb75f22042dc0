# Where data and runs live; override with env PVHDET_DATA or `paths.data_dir=...`.
root_dir: ${oc.env:PVHDET_ROOT,.}
data_dir: ${oc.env:PVHDET_DATA,${paths.root_dir}/data}
output_dir: ${hydra:runtime.output_dir}
