#include "aggflow/communicator.hpp"

#include "aggflow/error.hpp"

#include <chrono>
#include <cstdlib>
#include <cstring>

#ifdef AGGFLOW_HAVE_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace aggflow {

void Communicator::start_exchange(const std::vector<Message>& sends, const std::vector<Message>& receives) const {
  // One rank has no neighbours: a lattice on one rank is not split, so nothing exchanges.
  if (!sends.empty() || !receives.empty()) throw Error("communicator: a point-to-point exchange needs several MPI ranks");
}

void Communicator::gather(const std::vector<std::uint8_t>& mine, std::vector<std::vector<std::uint8_t>>& out) const {
  out.assign(1, mine);
}

void Communicator::abort(int code) const { std::exit(code); }

bool launched_by_mpi() {
  if (const char* no = std::getenv("AGGFLOW_NO_MPI"); no && *no && std::strcmp(no, "0") != 0) return false;
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_SIZE");
}

bool built_with_mpi() {
#ifdef AGGFLOW_HAVE_MPI
  return true;
#else
  return false;
#endif
}

const Communicator& serial_communicator() {
  static const Communicator serial;
  return serial;
}

#ifdef AGGFLOW_HAVE_MPI
namespace {

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator() {
    int init = 0;
    MPI_Initialized(&init);
    if (!init) {
      MPI_Init(nullptr, nullptr);
      owns_ = true;
    }
    MPI_Comm_dup(MPI_COMM_WORLD, &comm_);
    MPI_Comm_rank(comm_, &rank_);
    MPI_Comm_size(comm_, &size_);
  }
  void finalize() {
    if (done_) return;
    done_ = true;
    MPI_Comm_free(&comm_);
    int fin = 0;
    MPI_Finalized(&fin);
    if (owns_ && !fin) MPI_Finalize();
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* v, std::size_t n) const override {
    if (n) MPI_Allreduce(MPI_IN_PLACE, v, static_cast<int>(n), MPI_DOUBLE, MPI_SUM, comm_);
  }
  void max(double* v, std::size_t n) const override {
    if (n) MPI_Allreduce(MPI_IN_PLACE, v, static_cast<int>(n), MPI_DOUBLE, MPI_MAX, comm_);
  }
  bool any(bool b) const override {
    int x = b ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &x, 1, MPI_INT, MPI_LOR, comm_);
    return x != 0;
  }
  void start_exchange(const std::vector<Message>& sends, const std::vector<Message>& receives) const override {
    if (!requests_.empty()) throw Error("communicator: an exchange is already in flight");
    for (const auto& r : receives) {
      requests_.emplace_back();
      MPI_Irecv(r.data, static_cast<int>(r.bytes), MPI_BYTE, r.peer, r.tag, comm_, &requests_.back());
    }
    for (const auto& s : sends) {
      requests_.emplace_back();
      MPI_Isend(s.data, static_cast<int>(s.bytes), MPI_BYTE, s.peer, s.tag, comm_, &requests_.back());
    }
  }
  void finish_exchange() const override {
    if (requests_.empty()) return;
    const auto t0 = std::chrono::steady_clock::now();
    MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
    requests_.clear();
    wait_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  void gather(const std::vector<std::uint8_t>& mine, std::vector<std::vector<std::uint8_t>>& out) const override {
    const int n = static_cast<int>(mine.size());
    std::vector<int> counts(rank_ == 0 ? size_ : 0), displs;
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm_);
    std::vector<std::uint8_t> all;
    if (rank_ == 0) {
      displs.resize(size_);
      int total = 0;
      for (int r = 0; r < size_; ++r) displs[r] = total, total += counts[r];
      all.resize(static_cast<std::size_t>(total));
    }
    MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, 0, comm_);
    out.clear();
    if (rank_ != 0) return;
    for (int r = 0; r < size_; ++r) out.emplace_back(all.begin() + displs[r], all.begin() + displs[r] + counts[r]);
  }
  void abort(int code) const override { MPI_Abort(comm_, code); }
  double exchange_seconds() const override { return wait_s_; }

 private:
  MPI_Comm comm_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  bool owns_ = false, done_ = false;
  mutable std::vector<MPI_Request> requests_;
  mutable double wait_s_ = 0.0;
};

MpiCommunicator* the_world = nullptr;

}  // namespace
#endif

const Communicator& world() {
#ifdef AGGFLOW_HAVE_MPI
  if (launched_by_mpi()) {
    if (!the_world) the_world = new MpiCommunicator();
    return *the_world;
  }
#endif
  return serial_communicator();
}

void finalize_world() {
#ifdef AGGFLOW_HAVE_MPI
  if (the_world) the_world->finalize();
#endif
}

}  // namespace aggflow
