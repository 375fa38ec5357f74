# Fixed sphere in a simple cubic array, chi = 2R/L = 0.25 (R = 2 dx, L = 16 dx), Stokes flow driven by a
# uniform body force; drag factor K = F / (6 pi mu R U) against Sangani & Acrivos (1982), K = 1.5304
# (docs/ibm.md). U is the mean (superficial) velocity over the cell. Also reports the hydrodynamic
# radius and its offset from Rp. Run with
#   aggflow run configs/validation/ibm-drag-chi025.yaml --out DIR
# summary.json then holds validation: {name, quantity, value, reference, error, tolerance, passed}.
description: IBM validation, drag on a fixed sphere in a periodic array, chi = 0.25
particles: {radius_m: 1.0e-6}
fluid: {viscosity_Pa_s: 1.0e-3, density_kg_m3: 1000, shear_rate_1_s: 265.259}
aggregate: {type: from_file, path: ibm-sphere.csv}   # next to this file
flow:
  type: lbm_ibm
  nx: 16
  ny: 16
  nz: 16
  resolution: 2              # Rp = 2 dx
  tau: 1.0                   # dt = 4.1667e-8 s
  boundary: periodic
  initial: rest
  body_force_N_m3: [2.88e5, 0, 0]   # lattice force density 1e-6
  fixed: true
  ibm_validation: sphere_drag
  ibm_validation_tolerance: 0.02
interactions: []             # a single sphere: no pair forces
integrator: {type: semi_implicit}
run:
  threads: 1                   # small lattice: one thread
  dt_s: 4.1666666666666666e-08   # one DEM step per lattice step (the sphere is held)
  duration_s: 1.25e-04          # 3000 lattice steps, 7 relaxation times of the mean flow
