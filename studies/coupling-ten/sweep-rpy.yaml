# The coupling comparison on the ten reference aggregates, the RPY mobility (README.md):
# (Ff/p)max = 1e-9 N, F*n = F*t = 1, the default tangential law (two_spring), each to breakage or
# three revolutions (strain 12 pi, 14.2 ms at the shear rate of this row, 2652.6 1/s).
#
#   build/aggflow sweep studies/coupling-ten/sweep-rpy.yaml --out runs/coupling-ten/rpy
description: RPY mobility, reference aggregates 1-10, (Ff/p)max = 1e-9 N, F*n = F*t = 1, three revolutions
base: ../../configs/reference-overdamped.yaml
jobs: 2
set:
  study.ffp_max_N: 1.0e-9
  study.fn_ratio: 1
  study.ft_ratio: 1
  run.duration_strain: 37.699112   # three revolutions of strain 4 pi
  run.until_steady: false
  run.sample_interval_strain: 0.02
  observables[0].stop_on_breakage: true
  outputs: []
  flow: {type: rpy}
axes:
  study.aggregate: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
