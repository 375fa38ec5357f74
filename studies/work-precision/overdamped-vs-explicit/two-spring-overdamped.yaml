# The default tangential law (form: two_spring) on the explicit update (the study's scheme,
# configs/reference.yaml) and with `overdamped` (two-spring-overdamped.yaml, inertia-free and with
# inertia), side by side: the 40 F*n = 1 aggregate-rows of the table above, (Ff/p)max = 1e-9 N,
# F*t = 10, 1, 0.1, 0.01, to five revolutions (strain 63) or to breakage (README.md, "With the two
# springs").
#
#   build/aggflow sweep studies/work-precision/overdamped-vs-explicit/two-spring-overdamped.yaml --out runs/ts-overdamped --jobs 2
description: "F*n = 1 at (Ff/p)max 1e-9 N, two_spring, overdamped, to strain 63 or breakage"
base: ../../../configs/reference-overdamped.yaml
set:
  interactions[2].form: two_spring
  run.duration_strain: 63
  run.until_steady: false
  observables[0].stop_on_breakage: true
  outputs: []
axes:
  integrator.inertia: [false, true]
  study.aggregate: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
  study.ffp_max_N: [1.0e-9]
  study.fn_max_N: [1.0e-9]
  study.ft_max_N: [1.0e-8, 1.0e-9, 1.0e-10, 1.0e-11]
