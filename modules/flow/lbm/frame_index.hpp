#pragma once
// The frames a field file holds (group name and time of each), kept in a checkpoint so that a
// resumed run reopens the file and goes on indexing it (docs/checkpoint.md).

#include "aggflow/state_archive.hpp"

#include <string>
#include <vector>

namespace aggflow::lbm {

struct FrameIndex {
  struct Frame {
    std::string group;
    double time;
  };
  std::vector<Frame> frames;

  void save(const StateArchive::Scope& a) const {
    std::string groups;
    std::vector<double> times;
    for (const auto& f : frames) groups += f.group + '\n', times.push_back(f.time);
    a.put("groups", groups);
    a.put("times", times);
  }
  static FrameIndex load(const StateArchive::Scope& a) {
    FrameIndex ix;
    const auto& times = a.doubles("times");
    const std::string& groups = a.text("groups");
    std::size_t pos = 0;
    for (double t : times) {
      const std::size_t end = groups.find('\n', pos);
      if (end == std::string::npos) throw CheckpointError("checkpoint: the field frame index is incomplete");
      ix.frames.push_back({groups.substr(pos, end - pos), t});
      pos = end + 1;
    }
    return ix;
  }
};

}  // namespace aggflow::lbm
