# The test of the steady test (studies/grid-two-spring/README.md, "Findings"): three survivors
# per force-ratio row of sweep.yaml (the first three by aggregate; all of a row with fewer),
# rerun with every horizon of the steady test doubled (window 20 revolutions, at least 40, cap
# strain 2640, 210 revolutions). Up to where the first run stopped, a case is the same run; the
# difference of the row means of df_limit is what doubling the horizon moves.
#
#   build/aggflow sweep studies/grid-two-spring/sweep-doubled.yaml --out runs/grid-two-spring-doubled --jobs 2
description: "the two_spring grid's survivors, three per row, with the steady test's horizons doubled"
base: ../../configs/reference-overdamped.yaml
set:
  interactions[2].form: two_spring
  run.duration_strain: 2640
  run.until_steady: true
  run.steady_window_revolutions: 20
  run.steady_min_revolutions: 40
  observables[0].stop_on_breakage: true
  outputs: []
cases:
  - {id: a01_ffp1.0e-11_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: a02_ffp1.0e-11_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: a03_ffp1.0e-11_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 100}}
  - {id: a01_ffp1.0e-11_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: a02_ffp1.0e-11_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: a03_ffp1.0e-11_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 10}}
  - {id: a01_ffp1.0e-11_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: a02_ffp1.0e-11_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: a03_ffp1.0e-11_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 100, study.ft_ratio: 1}}
  - {id: a01_ffp1.0e-11_Fn1.0e-10_Ft1.0e-9, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: a02_ffp1.0e-11_Fn1.0e-10_Ft1.0e-9, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: a03_ffp1.0e-11_Fn1.0e-10_Ft1.0e-9, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-11, study.fn_ratio: 10, study.ft_ratio: 100}}
  - {id: a01_ffp1.0e-10_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: a02_ffp1.0e-10_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: a03_ffp1.0e-10_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 10}}
  - {id: a01_ffp1.0e-10_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: a02_ffp1.0e-10_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: a03_ffp1.0e-10_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 1}}
  - {id: a01_ffp1.0e-10_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: a02_ffp1.0e-10_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: a03_ffp1.0e-10_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-10, study.fn_ratio: 10, study.ft_ratio: 0.1}}
  - {id: a01_ffp1.0e-9_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: a05_ffp1.0e-9_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 5, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: a07_ffp1.0e-9_Fn1.0e-9_Ft1.0e-9, set: {study.aggregate: 7, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 1}}
  - {id: a01_ffp1.0e-9_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: a02_ffp1.0e-9_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 2, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: a03_ffp1.0e-9_Fn1.0e-9_Ft1.0e-10, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.1}}
  - {id: a01_ffp1.0e-9_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 1, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.01}}
  - {id: a03_ffp1.0e-9_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 3, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.01}}
  - {id: a04_ffp1.0e-9_Fn1.0e-9_Ft1.0e-11, set: {study.aggregate: 4, study.ffp_max_N: 1.0e-9, study.fn_ratio: 1, study.ft_ratio: 0.01}}
