# Fixed sphere (R = 4 dx) at the centre of a simple shear between moving walls (32^3 nodes): torque
# against 8 pi mu R^3 gamma-dot / 2 (docs/ibm.md). The lattice runs 100 times faster than the
# physical shear (flow.lattice_speedup, lattice Re_p = 0.027: still Stokes flow, docs/ibm.md). Run with
#   aggflow run configs/validation/ibm-torque.yaml --out DIR
# summary.json then holds validation: {name, quantity, value, reference, error, tolerance, passed}.
description: IBM validation, torque on a fixed sphere in simple shear
particles: {radius_m: 1.0e-6}
fluid: {viscosity_Pa_s: 1.0e-3, density_kg_m3: 1000, shear_rate_1_s: 265.259}
aggregate: {type: from_file, path: ibm-sphere.csv}   # next to this file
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
  fixed: true
  ibm_validation: sphere_torque
  ibm_validation_tolerance: 0.03
interactions: []             # a single sphere: no pair forces
integrator: {type: semi_implicit}
run:
  threads: 1                   # small lattice: one thread
  dt_s: 1.0416666666666666e-06
  duration_s: 4.1666666666666665e-04   # 400 lattice steps (strain 0.11)
