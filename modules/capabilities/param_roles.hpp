#pragma once
// The roles by which the study block finds the tangential model's parameters (docs/study.md): a law
// that declares them is the one whose k_t and d_max the study's F*t sets, whatever its name (a
// plugin's law included). One spelling for the law that declares a role and the block that reads it.

namespace aggflow::modules::roles {

inline constexpr const char* kTangentialStiffness = "tangential_stiffness";      ///< k_t, N/m
inline constexpr const char* kCriticalElongationRel = "critical_elongation_rel";  ///< d_max / (2 Rp)
inline constexpr const char* kTangentialForm = "tangential_form";  ///< "two_spring" when a bond is the study's two springs

}  // namespace aggflow::modules::roles
