// Test plugin: a well-formed plugin registering one interaction model.
#include <aggflow/plugin.hpp>

namespace {
class ConstantPush final : public aggflow::InteractionModel {
 public:
  static void declare(aggflow::ParamDecl& d) { d.real("force_N", 1e-12, "N", "constant repulsion within the cut-off").non_negative(); }
  ConstantPush(const aggflow::Params& p, const aggflow::Scene&) : f_(p.real("force_N")) {}
  double cutoff_gap(double, double) const override { return 1e-7; }
  double normal_force(double, double, double) const override { return f_; }
  void add_forces(const aggflow::ParticleState& s, const aggflow::PairView& pv, aggflow::ForceAccumulator& acc,
                  const aggflow::Clock&) const override {
    for (const auto& p : pv.pairs) {
      Eigen::Vector3d n = (s.x[p.j] - s.x[p.i]).normalized();
      acc.gamma[p.j] += f_ * n;
      acc.gamma[p.i] -= f_ * n;
    }
  }
 private:
  double f_;
};
}  // namespace

AGGFLOW_PLUGIN("test_good", "0.1")
extern "C" void aggflow_plugin_register(aggflow::Registries* r) {
  r->interactions.add<ConstantPush>("test_constant_push", "test: constant repulsion");
}
