# The breakage-kernel campaign of configs/kernel-reference.yaml at N = 200, with M = 30 realisations
# (docs/breakage-kernel.md): the same material, flow, shear rates, cap and tangential law.
#
#   build/aggflow kernel configs/kernel-reference-n200.yaml --out runs/kernel-reference-n200 --jobs 2
description: breakage kernel, study reference material, free draining, N = 200
material:
  fn_max_N: 1.0e-9      # (Fn)max, the cohesive force barrier
  ft_max_N: 1.0e-11     # (Ft)max = k_t d_max
  radius_m: 1.0e-6      # Rp
fluid: {viscosity_Pa_s: 1.0e-3}
flow: free_draining
sizes: [200]
shear_rates_1_s: {from: 1500, to: 60000, count: 6}   # log-spaced: F*n from 1.8 to 0.044
df_target: 2.30
realisations: 30       # M per (N, G)
cap_strain: 20
seed: 3000001        # seeds apart from the N = 20, 50 and 100 campaigns'
set:
  interactions[2].form: split   # the tangential law the shipped kernel (studies/breakage-kernel) was computed with
