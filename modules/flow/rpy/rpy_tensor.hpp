#pragma once
// The Rotne-Prager-Yamakawa mobility of equal spheres and the far-field disturbance of an imposed
// rate of strain (docs/flow.md, "rpy"). Pure functions: the flow component and the tests share them.
//
// Sources: Rotne & Prager 1969 (J. Chem. Phys. 50, 4831) and Yamakawa 1970 (J. Chem. Phys. 53, 436)
// for separated spheres; Wajnryb, Mizerski, Zuk & Szymczak 2013 (J. Fluid Mech. 731, R3, eqs. 19-24)
// for the translation, rotation and coupling blocks of overlapping spheres (r < 2a); Batchelor &
// Green 1972 (J. Fluid Mech. 56, 375) for the disturbance of a force-free sphere in a straining flow.

#include "modules/simd/cpu_level.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <optional>
#include <vector>

namespace aggflow::modules::rpy {

/// The blocks that couple sphere i to sphere j (i != j) in the grand mobility, r = x_i - x_j:
/// U_i += tt F_j + c (T_j x n), Omega_i += c (F_j x n) + rr T_j, with n = r / |r|.
struct PairBlocks {
  double tt_iso = 0.0, tt_nn = 0.0;  ///< tt = tt_iso I + tt_nn n n^T, 1/(Pa s m)
  double rr_iso = 0.0, rr_nn = 0.0;  ///< rr = rr_iso I + rr_nn n n^T, 1/(Pa s m^3)
  double c = 0.0;                    ///< the translation-rotation coupling, 1/(Pa s m^2)
  Eigen::Vector3d n = Eigen::Vector3d::Zero();  ///< unit vector from j to i (0 for coincident spheres)
};

/// Blocks of two spheres of radius a at r = x_i - x_j in a fluid of viscosity mu.
PairBlocks pair_blocks(const Eigen::Vector3d& r, double a, double mu);

/// Velocity du and rotation dw of sphere i caused by force-free, torque-free sphere j (both of
/// radius a, r = x_i - x_j) in the imposed rate of strain E: the exact single-sphere disturbance,
/// with Faxen's correction at sphere i (first reflection; Batchelor & Green 1972 to O(r^-5)). For
/// r < 2a the coefficients are those at r = 2a.
void strain_disturbance(const Eigen::Vector3d& r, double a, const Eigen::Matrix3d& E, Eigen::Vector3d& du,
                        Eigen::Vector3d& dw);

/// The 6N x 6N grand mobility of spheres of radius a at x, ordered (U_0, Omega_0, U_1, ...) against
/// (F_0, T_0, F_1, ...). For tests and validation cases; the flow applies it row by row.
Eigen::MatrixXd grand_mobility(const std::vector<Eigen::Vector3d>& x, double a, double mu);

/// How apply_mobility runs: its vector instructions and its threads.
struct ProductOptions {
  std::optional<simd::Level> level;  ///< unset: default_simd_level()
  int threads = 0;                   ///< OpenMP threads (0: the run's)
  std::size_t threads_from = 256;    ///< fewer spheres run on one thread (the fork costs more than the rows)
};

/// The widest vectors of this CPU (AGGFLOW_RPY_NO_AVX512, AGGFLOW_RPY_NO_AVX2 cap it).
simd::Level default_simd_level();

/// U = M (F, T) for all spheres, row by row in O(N^2) without forming M (added to U and W); with E,
/// also the strain disturbance of every pair (strain_disturbance). The result does not depend on
/// the number of threads; the vector level changes it by round-off.
void apply_mobility(const std::vector<Eigen::Vector3d>& x, double a, double mu, const std::vector<Eigen::Vector3d>& F,
                    const std::vector<Eigen::Vector3d>& T, std::vector<Eigen::Vector3d>& U,
                    std::vector<Eigen::Vector3d>& W, const Eigen::Matrix3d* E = nullptr,
                    const ProductOptions& opt = {});

}  // namespace aggflow::modules::rpy
