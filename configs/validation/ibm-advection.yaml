# Free sphere (R = 4 dx) 1.25 Rp above the zero-velocity plane of a simple shear between moving walls (32^3 nodes): its velocity
# against the undisturbed flow at its centre, gamma-dot z_c (docs/ibm.md). The lattice runs 100 times faster than the
# physical shear (flow.lattice_speedup, lattice Re_p = 0.027: still Stokes flow, docs/ibm.md). Run with
#   aggflow run configs/validation/ibm-advection.yaml --out DIR
# summary.json then holds validation: {name, quantity, value, reference, error, tolerance, passed}.
description: IBM validation, a free sphere is advected with the flow at its centre
particles: {radius_m: 1.0e-6}
fluid: {viscosity_Pa_s: 1.0e-3, density_kg_m3: 1000, shear_rate_1_s: 265.259}
aggregate: {type: from_file, path: ibm-sphere-offset.csv, center: false}   # next to this file
flow:
  type: lbm_ibm
  nx: 32
  ny: 32
  nz: 32
  resolution: 4
  tau: 1.0
  boundary: walls
  initial: shear
  lattice_speedup: 100       # lattice step 1.0417e-6 s
  fixed: false
  ibm_validation: advection
  ibm_validation_tolerance: 0.03
interactions: []             # a single sphere: no pair forces
integrator: {type: semi_implicit}
run:
  threads: 1                   # small lattice: one thread
  dt_s: 1.0416666666666666e-07   # 10 DEM steps per lattice step
  duration_s: 4.1666666666666665e-04   # 400 lattice steps (strain 0.11)
