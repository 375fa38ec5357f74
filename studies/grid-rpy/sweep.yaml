# The study grid at the long-time limit with hydrodynamic interactions (flow `rpy`; studies/grid-rpy/README.md):
# every combination of the study's three force columns, (Ff/p)max x (Fn)max x (Ft)max, each in
# {1e-9, 1e-10, 1e-11} N (27 combinations), times the 10 reference aggregates: 270 cases of
# configs/reference-overdamped.yaml (the inertia-free integrator `overdamped`,
# `tangential_spring` with form: two_spring), with `flow: rpy`, the Rotne-Prager-Yamakawa mobility, for
# comparison with studies/grid-two-spring (free draining). A survivor runs until the windowed steady test passes
# (run.steady_window_revolutions, capped at strain 1320, 105 revolutions; docs/composing-runs.md);
# a case stops at breakage. The 270 cases hold 19 distinct force-ratio rows: with merge_equal_ratios
# each of the 190 distinct cases runs once and is reported under every (Ff/p)max it stands for
# (docs/studies.md, "Cases that share their force ratios").
#
#   build/aggflow sweep studies/grid-rpy/sweep.yaml --out runs/grid-rpy --jobs 2
description: "study grid, rpy, two_spring, to breakage or the long-time limit (cap strain 1320)"
base: ../../configs/reference-overdamped.yaml
merge_equal_ratios: true
set:
  interactions[2].form: two_spring   # pinned: the comparison with the free-draining grid depends on it
  flow.type: rpy
  integrator.krylov_dim: 30          # the stiff rows need more than the default 10 Krylov vectors per Newton iteration
  run.duration_strain: 1320
  run.until_steady: true
  observables[0].stop_on_breakage: true
  outputs: []                        # the tables need summary.json and timeseries.csv only
# The aggregate varies fastest and (Ft)max falls: the costliest row, F*n = 1, F*t = 100 (stick-slip
# of stiff springs on weak bonds; docs/integrators.md), comes last, after every other case.
axes:
  study.ffp_max_N: [1.0e-9, 1.0e-10, 1.0e-11]
  study.fn_max_N: [1.0e-9, 1.0e-10, 1.0e-11]
  study.ft_max_N: [1.0e-11, 1.0e-10, 1.0e-9]
  study.aggregate: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
