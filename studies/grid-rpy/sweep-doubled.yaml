# The test of the steady test for the RPY grid (studies/grid-rpy/README.md): three survivors per
# force-ratio row of sweep.yaml (the first three by aggregate), rerun with every horizon of the steady
# test doubled (window 20 revolutions, at least 40, cap strain 2640, 210 revolutions), as
# studies/grid-two-spring/sweep-doubled.yaml does for free draining. About 6 core-hours.
#
#   build/aggflow sweep studies/grid-rpy/sweep-doubled.yaml --out runs/grid-rpy-doubled --jobs 2
#   tools/study_results.py doubling studies/grid-rpy runs/grid-rpy-doubled
description: "the rpy grid's survivors, three per row, with the steady test's horizons doubled"
base: ../../configs/reference-overdamped.yaml
set:
  interactions[2].form: two_spring
  flow.type: rpy
  integrator.krylov_dim: 30
  run.duration_strain: 2640
  run.until_steady: true
  run.steady_window_revolutions: 20
  run.steady_min_revolutions: 40
  observables[0].stop_on_breakage: true
  outputs: []
cases:
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-10_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-10_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-10_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-11_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-11_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: ffp1.0e-11_Fn1.0e-9_Ft1.0e-11_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: ffp1.0e-11_Fn1.0e-10_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-10_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-10_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-10_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-10_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-10_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-11_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-11_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-10_Fn1.0e-9_Ft1.0e-11_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-11_Fn1.0e-11_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 1, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-11_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 1, study.ft_ratio: 100}}
  - {id: ffp1.0e-11_Fn1.0e-11_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 1, study.ft_ratio: 100}}
  - {id: ffp1.0e-10_Fn1.0e-10_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 1, study.ft_ratio: 10}}
  - {id: ffp1.0e-10_Fn1.0e-10_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 1, study.ft_ratio: 10}}
  - {id: ffp1.0e-10_Fn1.0e-10_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 1, study.ft_ratio: 10}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-9_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-9_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-9_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-10_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-10_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-10_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-11_a01, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.01}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-11_a02, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.01}}
  - {id: ffp1.0e-9_Fn1.0e-9_Ft1.0e-11_a03, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-09, study.fn_ratio: 1, study.ft_ratio: 0.01}}
