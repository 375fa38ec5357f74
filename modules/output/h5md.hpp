#pragma once
// The `h5md` output: particle trajectories in H5MD 1.1 (docs/aggregates.md "H5MD layout").

#include "aggflow/components.hpp"
#include "aggflow/hdf5.hpp"

#include <memory>
#include <string>

namespace aggflow::outputs {

class H5md : public Output {
 public:
  static void declare(ParamDecl& d);
  H5md(const Params& p, const Scene& s);
  ~H5md() override;
  void open(const Scene& s, const ParticleState& st, const nlohmann::json& resolved_config, bool resume) override;
  long long interval() const override { return interval_; }
  void write(const ParticleState& s, const Clock& c, const PairView& pairs) override;
  std::vector<std::string> files() const override { return {file_}; }
  void flush() override;
  void save(const StateArchive::Scope& a) const override;
  void restore(const StateArchive::Scope& a) override;
  void finish() override;
  void summary(nlohmann::json& j) const override;

  const std::string& filename() const { return filename_; }
  long long frames() const { return frames_; }

 private:
  struct Series {
    h5::Dataset step, time, value;
    void append(long long step, double time, const double* v, std::size_t n);
    void append(long long step, double time, const std::int64_t* v, std::size_t n);
  };
  static Series make_series(const h5::Group& g, const std::vector<std::uint64_t>& shape, bool integer);
  static Series open_series(const h5::Group& g);
  void reopen();  ///< after a resume: the file is as at the checkpoint; append to it

  std::string file_, author_;
  double interval_strain_;
  double bond_gap_;
  long long interval_ = 1;
  std::string filename_;
  std::unique_ptr<h5::File> h5_;
  Series pos_, vel_, omega_, bonds_, df_, rg_, clusters_, nbonds_;
  std::size_t n_ = 0, max_bonds_ = 0;
  long long frames_ = 0, last_step_ = -1;
  double rp_ = 0.0;
};

}  // namespace aggflow::outputs
