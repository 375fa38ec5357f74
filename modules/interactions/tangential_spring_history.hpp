#pragma once
// The tangential springs' continuous form (docs/integrators.md, "overdamped"): the sliding and
// bending elongations of a bonded pair as six state variables with the rates of spring::rates, the
// cap as a fast slip back to d_max (cap_mode slide) or as events at d_max (reset, lose), and the
// analytic derivative blocks of an implicit integrator's preconditioner. The same law as the
// explicit update of tangential_spring.hpp, for an integrator that carries the history as state.

#include <cstdint>
#include <vector>
#include "aggflow/history_state.hpp"
#include "modules/interactions/tangential_spring.hpp"

namespace aggflow::modules {

class TangentialSpringHistory final : public HistoryDynamics {
 public:
  /// Slot modes.
  enum : std::uint8_t { kBondedMode = 0, kLostMode = 1 };  ///< kLostMode: cap_mode lose took the springs

  explicit TangentialSpringHistory(const spring::Settings& st) : st_(st) {}
  /// The offset of the law's columns in a history row.
  void bind(std::size_t offset) { off_ = offset; }

  std::size_t width() const override { return 6; }
  std::vector<HistoryVariable> variables() const override;
  double existence_gap() const override { return st_.bond_gap; }
  void set_scales(const HistoryScales& s) override;
  double relaxation_time() const override { return tau_slip_; }
  double tolerance_scale(std::size_t) const override { return spring_scale_; }
  bool load(const double* row, double* slot, std::uint8_t& mode) const override;
  void clear(double* row) const override;
  void unpack(const ParticleState& trial, const HistorySlots& slots, const double* y, ContactHistory& h) const override;
  void rates(const HistoryKinematics& k, const HistorySlots& slots, const double* y, double* ydot) const override;
  std::size_t roots_per_slot() const override { return st_.cap_is_event() ? 2 : 0; }
  void roots(const HistorySlots& slots, const double* y, double* g) const override;
  void on_roots(const HistorySlots& slots, const int* found, double* y) override;
  void on_start(const HistorySlots& slots, double* y) override;
  std::unique_ptr<HistoryJacobian> jacobian() const override;
  void summary(nlohmann::json& j) const override;
  /// The event counters (spring_resets, springs_lost), for the law's checkpoint.
  std::vector<std::int64_t> counters() const { return {spring_resets_, springs_lost_}; }
  void set_counters(const std::vector<std::int64_t>& c) { spring_resets_ = c.at(0), springs_lost_ = c.at(1); }

 private:
  void cap_event(std::size_t q, unsigned passed, const HistorySlots& slots, double* y);

  spring::Settings st_;
  std::size_t off_ = 0;
  double d_max_ = 0.0, tau_slip_ = 1.0, spring_scale_ = 0.0;
  long spring_resets_ = 0, springs_lost_ = 0;
};

}  // namespace aggflow::modules
