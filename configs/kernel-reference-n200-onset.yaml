# The breakage-kernel campaign at N = 200 below the shear rates of configs/kernel-reference.yaml
# (the onset), with M = 30 realisations (docs/breakage-kernel.md): the same material, flow, cap and
# tangential law. At N = 200 every run of configs/kernel-reference-n200.yaml breaks, down to its
# lowest G.
#
#   build/aggflow kernel configs/kernel-reference-n200-onset.yaml --out runs/kernel-reference-n200-onset --jobs 2
description: breakage kernel, study reference material, free draining, N = 200, the onset
material:
  fn_max_N: 1.0e-9      # (Fn)max, the cohesive force barrier
  ft_max_N: 1.0e-11     # (Ft)max = k_t d_max
  radius_m: 1.0e-6      # Rp
fluid: {viscosity_Pa_s: 1.0e-3}
flow: free_draining
sizes: [200]
shear_rates_1_s: {from: 150, to: 1200, count: 4}   # log-spaced: F*n from 17.7 to 2.2, below the first campaign's range
df_target: 2.30
realisations: 30       # M per (N, G)
cap_strain: 20
seed: 4000001        # seeds apart from the other campaigns'
set:
  interactions[2].form: split   # the tangential law the shipped kernel (studies/breakage-kernel) was computed with
