#pragma once
// Reference values of the immersed boundary's validation cases (docs/ibm.md, "Validation"): the
// measured hydrodynamic-radius offset of the diffuse interface, the drag factor of a periodic array
// of spheres and the hydrodynamic radius a measured drag implies. LbmIbmFlow::validation_result()
// (validation_cases.cpp) compares a run with them.

namespace aggflow::lbm::ibm {

/// The diffuse interface's hydrodynamic-radius offset R_h - R (in dx) of a sphere without marker
/// retraction, against the relaxation time: measured with the sphere-drag validation (chi = 0.5,
/// R = 2..8 dx, marker spacing 0.8 dx, one forcing pass; the same offset to +-0.01 dx at every R)
/// at tau = 0.65, 0.8, 1, 1.5 and interpolated linearly (held constant outside). The default
/// retraction is this offset at the run's tau (0.36 dx at tau = 1; docs/ibm.md, "Retraction and tau").
double hydrodynamic_offset_dx(double tau);

/// Sangani & Acrivos (1982) drag factor of a simple cubic array, K(chi) with chi = 2R/L, from the
/// series K^-1 = 1 - 1.7601 phi^1/3 + phi - 1.5593 phi^2 + 3.9799 phi^8/3 - 3.0734 phi^10/3.
double sangani_acrivos_K(double chi);
/// The tabulated values (Sangani & Acrivos 1982; docs/ibm.md) where chi is 0.125, 0.25 or 0.5, else the series.
double sangani_acrivos_reference(double chi);
/// Hydrodynamic radius: R_h with F = 6 pi mu R_h U K(2 R_h / L) (bisection), SI in, SI out.
double hydrodynamic_radius(double F, double mu, double U, double L, double R_guess);

}  // namespace aggflow::lbm::ibm
