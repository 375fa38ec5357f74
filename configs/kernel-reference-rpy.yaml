# The breakage-kernel campaign of configs/kernel-reference-two-spring.yaml with hydrodynamic
# interactions (flow rpy) at N = 20 and 50, M = 30 realisations (docs/breakage-kernel.md): the same
# material, shear rates, cap and tangential law; its seeds are those of that campaign's first 30
# realisations at N = 20 and 50, so that each (N, G, realisation) starts from the same aggregate
# in both.
#
#   build/aggflow kernel configs/kernel-reference-rpy.yaml --out runs/kernel-reference-rpy --jobs 2
description: breakage kernel, study reference material, RPY, N = 20 and 50
material:
  fn_max_N: 1.0e-9      # (Fn)max, the cohesive force barrier
  ft_max_N: 1.0e-11     # (Ft)max = k_t d_max
  radius_m: 1.0e-6      # Rp
fluid: {viscosity_Pa_s: 1.0e-3}
flow: rpy
sizes: [20, 50]
shear_rates_1_s: {from: 1500, to: 60000, count: 6}   # log-spaced: F*n from 1.8 to 0.044
df_target: 2.30
realisations: 30       # M per (N, G)
cap_strain: 20
seed: 1
set:
  interactions[2].form: two_spring   # pinned: the comparison with the free-draining kernel depends on it
