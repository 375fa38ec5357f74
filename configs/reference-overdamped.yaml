# The study's reference case (configs/reference.yaml) with the inertia-free implicit integrator:
# the same physics in the Stokes-number-zero limit, steps that follow the shear, not the contact
# stiffness (docs/integrators.md, "overdamped"). Runs until <Df> is steady (the trend over a window of
# revolutions within run.steady_df_tolerance, docs/composing-runs.md), capped at a strain of 1320
# (105 revolutions: a slow creep of <Df> settles over tens of revolutions).
description: study reference case, free draining, aggregate 1, inertia-free implicit (overdamped)
study:
  aggregate: 1
  ffp_max_N: 1.0e-10
  fn_ratio: 10     # (Fn)max = 1e-9 N
  ft_ratio: 0.1    # (Ft)max = 1e-11 N
aggregate: {type: tunable_fractal}
interactions:
  - {type: van_der_waals}
  - {type: born_repulsion}
  - {type: tangential_spring}
flow: {type: free_draining}
integrator: {type: overdamped}
neighbors: {skin_rel: 0.5}   # the internal steps are long: a wider skin keeps the list valid for longer
observables:
  - {type: morphology}
outputs:
  - {type: h5md}
run:
  duration_strain: 1320    # the cap, 105 revolutions of strain 4 pi
  until_steady: true
  checkpoint_interval_strain: 12.566   # once per revolution: each checkpoint restarts the solver (docs/integrators.md, "Output step")
