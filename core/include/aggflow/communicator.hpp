#pragma once
// The processes of one run (docs/lbm.md, "Across machines with MPI"). A run started by an MPI launcher
// (`mpirun -np K aggflow run CONFIG`) has K ranks: the lattice is split over them and everything else
// (particles, observables, the time loop) is replicated, so that every rank takes the same decisions.
// Components talk to the other ranks only through this interface, so that the kernel and the
// plugins compile without MPI; a run without a launcher has the serial communicator (one rank, every
// call a no-op).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace aggflow {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  bool root() const { return rank() == 0; }
  /// Element-wise sum (max) over the ranks, in place, on every rank.
  virtual void sum(double* /*v*/, std::size_t /*n*/) const {}
  virtual void max(double* /*v*/, std::size_t /*n*/) const {}
  /// True on every rank when it is true on any.
  virtual bool any(bool b) const { return b; }
  /// One point-to-point message of a neighbour exchange.
  struct Message {
    int peer = 0;
    int tag = 0;
    void* data = nullptr;
    std::size_t bytes = 0;
  };
  /// Start the sends and receives (non-blocking); finish_exchange() waits for all of them. The
  /// buffers must stay valid until then. One exchange at a time per communicator (the serial one
  /// has no neighbours and refuses any message).
  virtual void start_exchange(const std::vector<Message>& sends, const std::vector<Message>& receives) const;
  virtual void finish_exchange() const {}
  /// Every rank's bytes, on rank 0 (out[r] = rank r's; empty elsewhere).
  virtual void gather(const std::vector<std::uint8_t>& mine, std::vector<std::vector<std::uint8_t>>& out) const;
  /// Stop every rank at once with this exit code (an error one rank met alone would leave the others
  /// waiting in their next collective call).
  virtual void abort(int code) const;
  /// Seconds spent waiting in the point-to-point exchanges so far (the halo cost; docs/lbm.md).
  virtual double exchange_seconds() const { return 0.0; }
};

/// Whether this process was started by an MPI launcher (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE set),
/// and not told to stay serial (AGGFLOW_NO_MPI, which `aggflow sweep` sets for its cases).
bool launched_by_mpi();
/// Whether this build can use MPI at all.
bool built_with_mpi();
/// The run's communicator: MPI_COMM_WORLD (MPI initialised on the first call) when launched by MPI
/// and built with it, else the serial one.
const Communicator& world();
/// The serial communicator.
const Communicator& serial_communicator();
/// MPI_Finalize when world() initialised MPI (at the end of main).
void finalize_world();

}  // namespace aggflow
