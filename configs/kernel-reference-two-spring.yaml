# The breakage kernel of the study's reference material (docs/breakage-kernel.md) with the default
# tangential law, `form: two_spring`: (Fn)max = 1e-9 N, (Ft)max = 1e-11 N, Rp = 1 um, water, free
# draining, inertia-free (overdamped). N = 20 and 50 with M = 100 over the six shear rates of
# configs/kernel-reference.yaml (G = 1,500-60,000 1/s); N = 100 and 200 with M = 30 over three more
# below them (from 164 1/s, F*n = 16), where the larger aggregates stop breaking.
#
#   build/aggflow kernel configs/kernel-reference-two-spring.yaml --out runs/kernel-two-spring --jobs 2
#
# Results: studies/breakage-kernel/README.md. A killed campaign resumes with the same command.
description: breakage kernel, study reference material, free draining, two_spring, N = 20-200
material:
  fn_max_N: 1.0e-9      # (Fn)max, the cohesive force barrier
  ft_max_N: 1.0e-11     # (Ft)max = k_t d_max
  radius_m: 1.0e-6      # Rp
fluid: {viscosity_Pa_s: 1.0e-3}
flow: free_draining
sizes:
  - 20
  - 50
  - {n: 100, realisations: 30, shear_rates_1_s: [164, 343, 717.3, 1500, 3136.97, 6560.25, 13719.4, 28690.6, 60000]}
  - {n: 200, realisations: 30, shear_rates_1_s: [164, 343, 717.3, 1500, 3136.97, 6560.25, 13719.4, 28690.6, 60000]}
shear_rates_1_s: {from: 1500, to: 60000, count: 6}   # log-spaced: F*n from 1.8 to 0.044
df_target: 2.30
realisations: 100      # M per (N, G) for N = 20 and 50
cap_strain: 20
seed: 1
set:
  interactions[2].form: two_spring   # pinned: the comparison with the split kernel depends on it
