#include "modules/integrators/history_slots.hpp"

#include "modules/integrators/history_fd_jacobian.hpp"

#include <algorithm>

namespace aggflow::modules {

namespace {
double gap(const std::vector<Eigen::Vector3d>& x, const std::vector<double>& radius, const Pair& p) {
  return (x[p.j] - x[p.i]).norm() - radius[p.i] - radius[p.j];
}
}  // namespace

void HistoryState::bind(const std::vector<InteractionModel*>& models, const HistoryScales& scales, std::size_t ns,
                        double velocity_scale) {
  laws_.clear();
  ns_ = ns;
  for (std::size_t k = 0; k < models.size(); ++k) {
    InteractionModel* m = models[k];
    if (m->history_width() == 0) continue;
    HistoryDynamics* form = continuous_history(*m);
    if (!form) continue;  // refused at set-up by the kernel (check_history_forms)
    Law& law = laws_.emplace_back();
    law.form = form;
    law.block = "interactions[" + std::to_string(k) + "]";
    form->set_scales(scales);
    law.width = form->width();
    law.roots = form->roots_per_slot();
    law.gap = form->existence_gap();
    law.margin = std::max(10.0 * law.gap, 0.02 * scales.radius);
    law.jacobian = form->jacobian();
    law.finite_differences = !law.jacobian;
    if (!law.jacobian) law.jacobian = std::make_unique<FiniteDifferenceJacobian>(*m, *form, velocity_scale);
  }
  layout();
}

void HistoryState::layout() {
  slots_size_ = roots_ = 0;
  for (Law& law : laws_) {
    law.y0 = ns_ + slots_size_, law.g0 = roots_;
    slots_size_ += law.width * law.cap;
    roots_ += (law.roots + 1) * law.cap;
  }
}

std::size_t HistoryState::slots() const {
  std::size_t s = 0;
  for (const Law& law : laws_) s += law.cap;
  return s;
}

double HistoryState::stiff_gap() const {
  if (laws_.empty()) return kContactGap;
  double g = 0.0;
  for (const Law& law : laws_) g = std::max(g, law.gap + law.margin);
  return g;
}

bool HistoryState::assign(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x,
                          const std::vector<double>& radius) {
  bool ok = true;
  for (Law& law : laws_) {
    law.pair_slot.assign(pairs.size(), kNoSlot);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const std::uint64_t kk = pair_key(pairs[k].i, pairs[k].j);
      if (auto it = law.slot_of.find(kk); it != law.slot_of.end()) {
        law.pair_slot[k] = it->second;
      } else if (gap(x, radius, pairs[k]) < law.gap + law.margin) {
        if (law.free_slots.empty()) {
          ok = false;
          continue;
        }
        law.pair_slot[k] = law.free_slots.back();
        law.free_slots.pop_back();
        law.slot_of.emplace(kk, law.pair_slot[k]);
        law.slot_pair[law.pair_slot[k]] = kk;
      }
    }
  }
  return ok;
}

void HistoryState::compact(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x,
                           const std::vector<double>& radius) {
  keep_.assign(laws_.size(), {});
  for (std::size_t l = 0; l < laws_.size(); ++l) {
    Law& law = laws_[l];
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (gap(x, radius, pairs[k]) < law.gap + law.margin) keep_[l].push_back(static_cast<std::uint32_t>(k));
    law.cap = keep_[l].size() + std::max<std::size_t>(16, keep_[l].size() / 2);
  }
  layout();
}

void HistoryState::fill(const std::vector<Pair>& pairs, const std::vector<Eigen::Vector3d>& x,
                        const std::vector<double>& radius, double* y, const Loader& load) {
  for (std::size_t l = 0; l < laws_.size(); ++l) {
    Law& law = laws_[l];
    const auto& keep = keep_[l];
    law.mode.assign(law.cap, 0);
    law.slot_of.clear();
    law.slot_pair.assign(law.cap, kNoPair);
    law.last_separation.assign(law.cap, -kChatterSteps), law.held.assign(law.cap, 0);
    for (std::size_t q = 0; q < keep.size(); ++q) {
      const std::size_t k = keep[q];
      law.slot_of.emplace(pair_key(pairs[k].i, pairs[k].j), static_cast<std::uint32_t>(q));
      law.slot_pair[q] = pair_key(pairs[k].i, pairs[k].j);
      load(l, k, y + law.y0 + law.width * q, law.mode[q]);
    }
    law.free_slots.clear();
    for (std::size_t q = law.cap; q-- > keep.size();) law.free_slots.push_back(static_cast<std::uint32_t>(q));
  }
  assign(pairs, x, radius);
}

HistoryState::Loader HistoryState::from_state(const double* y) const {
  struct Old {
    std::vector<std::uint32_t> pair_slot;
    std::vector<std::uint8_t> mode;
    std::vector<double> slots;
    std::size_t width;
  };
  std::vector<Old> old;
  for (const Law& law : laws_)
    old.push_back({law.pair_slot, law.mode, std::vector<double>(y + law.y0, y + law.y0 + law.width * law.cap), law.width});
  return [old = std::move(old)](std::size_t l, std::size_t k, double* slot, std::uint8_t& mode) {
    const Old& o = old[l];
    const bool had = k < o.pair_slot.size() && o.pair_slot[k] != kNoSlot;
    mode = had ? o.mode[o.pair_slot[k]] : 0;
    if (!had) return false;
    std::copy_n(o.slots.begin() + static_cast<std::ptrdiff_t>(o.width * o.pair_slot[k]), o.width, slot);
    return true;
  };
}

void HistoryState::unpack(const ParticleState& trial, const std::vector<Pair>& pairs, const double* y,
                          ContactHistory& h) {
  for (Law& law : laws_) law.form->unpack(trial, law.view(pairs), y + law.y0, h);
}

void HistoryState::rates(const HistoryKinematics& k, const std::vector<Pair>& pairs, const double* y, double* ydot) {
  for (Law& law : laws_) law.form->rates(k, law.view(pairs), y + law.y0, ydot + law.y0);
}

// Per slot: the law's roots, then g = gap - existence gap of the slot's pair (a free or held slot:
// the existence gap, "separated"), whose zero is where the pair's history goes or starts.
void HistoryState::root_functions(const std::vector<Pair>& pairs, const double* yv, const std::vector<double>& radius,
                                  double* g) {
  for (Law& law : laws_) {
    double* gl = g + law.g0;
    const std::size_t per = law.roots + 1;
    if (law.roots > 0) law.form->roots(law.view(pairs), yv + law.y0, gl);
    for (std::size_t q = 0; q < law.cap; ++q) {
      double beyond = law.gap;
      if (const std::uint64_t k = law.slot_pair[q]; !law.held[q] && k != kNoPair) {
        const std::size_t i = k >> 32, j = k & 0xffffffffu;
        const Eigen::Vector3d d(yv[3 * j] - yv[3 * i], yv[3 * j + 1] - yv[3 * i + 1], yv[3 * j + 2] - yv[3 * i + 2]);
        beyond = d.norm() - radius[i] - radius[j] - law.gap;
      }
      gl[per * q + per - 1] = beyond;
    }
  }
}

void HistoryState::root_directions(std::vector<int>& dir) const {
  dir.assign(roots_, -1);  // a law's root: g falling through zero; the existence gap: either way
  for (const Law& law : laws_)
    for (std::size_t q = 0; q < law.cap; ++q) dir[law.g0 + (law.roots + 1) * q + law.roots] = 0;
}

void HistoryState::act_on_roots(const std::vector<Pair>& pairs, const int* found, double* y, long steps_now) {
  for (Law& law : laws_) {
    const int* fl = found + law.g0;
    const std::size_t per = law.roots + 1;
    if (law.roots > 0) law.form->on_roots(law.view(pairs), fl, y + law.y0);
    double* ys = y + law.y0;
    for (std::size_t q = 0; q < law.cap; ++q) {
      const int crossed = fl[per * q + per - 1];
      if (crossed > 0) {
        std::fill(ys + law.width * q, ys + law.width * (q + 1), 0.0);
        law.mode[q] = 0;  // a pair that separated may form history again
        ++separations;
        // A pair that chatters at the gap (a law's force pushes it out, the normal bond pulls it
        // back) would stop the solver at every crossing, a few steps apart: when it separates
        // again within kChatterSteps internal steps of its last separation, its root is held at
        // "separated" until the output time, and BDF steps over the rest as without
        // events (the right-hand side decides by the gap either way; docs/integrators.md, "The cap
        // and the bond events").
        if (steps_now - law.last_separation[q] < kChatterSteps) law.held[q] = 1, ++holds;
        law.last_separation[q] = steps_now;
      } else if (crossed < 0) {
        ++formations;
      }
    }
  }
}

void HistoryState::on_start(const std::vector<Pair>& pairs, double* y) {
  for (Law& law : laws_) law.form->on_start(law.view(pairs), y + law.y0);
}

void HistoryState::release_holds() {
  for (Law& law : laws_) std::fill(law.held.begin(), law.held.end(), 0);
}

void HistoryState::commit(const ParticleState& s, const std::vector<Pair>& pairs, ContactHistory& h) {
  for (Law& law : laws_)
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto i = pairs[k].i, j = pairs[k].j;
      if ((s.x[j] - s.x[i]).norm() - s.radius[i] - s.radius[j] >= law.gap) {
        law.form->clear(h.row(k));
        // a pair that separated may form history again when it comes back (a mode such as cap_mode
        // lose's is cleared at the output steps, as the explicit update clears it at its steps)
        if (law.pair_slot[k] != kNoSlot) law.mode[law.pair_slot[k]] = 0;
      }
    }
}

}  // namespace aggflow::modules
