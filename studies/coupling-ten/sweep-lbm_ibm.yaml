# The coupling comparison on the ten reference aggregates, the resolved fluid (README.md):
# (Ff/p)max = 1e-9 N, F*n = F*t = 1, the default tangential law (two_spring), each to breakage or
# three revolutions (strain 12 pi, 14.2 ms at the shear rate of this row, 2652.6 1/s). LBM + IBM as in
# configs/compare-coupling-full.yaml, in a box of 32 Rp (64^3 nodes at Rp = 2 dx) instead of 24 Rp.
# A checkpoint every unit of strain: a stopped campaign loses at most that when it resumes.
#
#   build/aggflow sweep studies/coupling-ten/sweep-lbm_ibm.yaml --out runs/coupling-ten/lbm_ibm
description: LBM + IBM, reference aggregates 1-10, (Ff/p)max = 1e-9 N, F*n = F*t = 1, three revolutions, 32 Rp box
base: ../../configs/reference-overdamped.yaml
jobs: 2
set:
  study.ffp_max_N: 1.0e-9
  study.fn_ratio: 1
  study.ft_ratio: 1
  run.duration_strain: 37.699112   # three revolutions of strain 4 pi
  run.until_steady: false
  run.sample_interval_strain: 0.02
  run.checkpoint_interval_strain: 1.0
  run.dt_s: 1.0e-9
  neighbors.skin_rel: 0.05
  observables[0].stop_on_breakage: true
  outputs: []
  integrator: {type: semi_implicit}
  flow:
    type: lbm_ibm
    resolution: 2
    domain_rp: [32, 32, 32]    # 64^3 nodes
    tau: 1.0
    boundary: stress
    initial: shear
    # The fluid starts from the flow around the aggregate (docs/ibm.md, "Start-up").
    warmup_viscous_times: 2
    # The aggregate's Reynolds number at this shear rate is the study's own, 0.14: still Stokes flow
    # to a few per cent, above the default guard of 0.1.
    aggregate_reynolds_max: 0.2
axes:
  study.aggregate: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
