# Free draining against the resolved fluid (LBM + IBM, docs/ibm.md) on the same aggregate and forces:
# reference aggregate 1, (Ff/p)max = 1e-10 N, F*n = 10, F*t = 0.1 (configs/reference.yaml), strain 0.05.
# The lbm_ibm variant is the reduced resolution of configs/lbm-ibm-aggregate-reduced.yaml (Rp = 3 dx,
# 72^3 nodes, lattice_speedup 3): minutes on 2 cores. Format: `aggflow compare` (docs/studies.md on
# branch sweep):
#
#   build/aggflow compare configs/compare-coupling.yaml --out out/compare-coupling
#
# The same two runs by hand:
#   build/aggflow run configs/reference.yaml --set run.duration_strain=0.05 --set run.sample_interval_strain=0.0025 --set run.dt_s=1e-9 --set integrator.position_update=study --out out/cc/free_draining
#   build/aggflow run configs/lbm-ibm-aggregate-reduced.yaml --out out/cc/lbm_ibm
# (the result of this comparison: docs/ibm.md, "Free draining against the resolved flow").
description: free draining against LBM + IBM, reference aggregate 1, strain 0.05 (reduced lattice)
base: reference.yaml
jobs: 2
set:
  run.duration_strain: 0.05
  run.sample_interval_strain: 0.0025
  run.dt_s: 1.0e-9             # both variants at the DEM step and update of the documented run
  integrator.position_update: study   # (reference.yaml ships euler at 3e-9 s)
variants:
  - {name: free_draining, set: {flow.type: free_draining}}
  - name: lbm_ibm
    overlay:
      flow:
        type: lbm_ibm
        resolution: 3
        domain_rp: [24, 24, 24]
        tau: 1.0
        boundary: stress
        initial: shear
        lattice_speedup: 3
        field_interval: 1700
