# Two tiny cases of the reference config with trajectories, for the output readers' tests
# (tests/outputs/outputs_module.py).
description: two tiny cases for the output readers
base: ../../configs/reference.yaml
jobs: 2
set:
  run.duration_strain: 0.004
  run.sample_interval_strain: 0.001
  outputs: [{type: h5md, interval_strain: 0.001}]
axes:
  study.aggregate: [1, 2]
