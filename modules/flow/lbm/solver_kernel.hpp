#pragma once
// The lattice kernel (docs/lbm.md): Solver<Storage, Op>, the LatticeSolver of one storage policy
// (lattice.hpp) and one collision operator (collision.hpp), and add_collision<Op>, which registers an
// operator under a name (lattice_registry.hpp). Include it only to register an operator: each
// operator compiles its own kernels (four storages, each with the push, local and swapping passes
// in SSE2, AVX2 and AVX-512 variants of the row loop); the operator's call is inlined into the cell
// loop, so the only virtual call is LatticeSolver::step, once per lattice step.
//
// An operator is a class template on the value type T (float or double) with a constructor from
// Relaxation and `void operator()(T* g, T fx, T fy, T fz) const` that collides the 19 deviations
// g_i = f_i - w_i of one cell in place under the force (fx, fy, fz) (see Bgk in collision.hpp).

#include "modules/flow/lbm/collision.hpp"
#include "modules/flow/lbm/lattice_registry.hpp"
#include "modules/flow/lbm/solver.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace aggflow::lbm {

namespace detail {
/// AVX2 + FMA kernels when the CPU has them, unless AGGFLOW_LBM_NO_AVX2 is set.
bool simd_avx2();
/// AVX-512 kernels when the CPU has them, unless AGGFLOW_LBM_NO_AVX512 (or AGGFLOW_LBM_NO_AVX2) is set.
bool simd_avx512();
/// Lattices smaller than this are swept by one thread.
constexpr std::size_t kParallelMinCells = 32768;
}  // namespace detail

template <class S, template <class> class Op>
class Solver final : public LatticeSolver {
  using T = typename S::value_type;    // arithmetic
  using P = typename S::stored_type;   // storage (T, or 16 bits for half)

 public:
  explicit Solver(const SolverSpec& spec)
      : LatticeSolver(spec), pop_(storage(), spec.streaming == Streaming::TwoLattice, spec.pad_populations),
        op_(spec.relax) {
    threads_ = spec.threads > 0 ? spec.threads : omp_get_max_threads();
    parallel_ = threads_ > 1 && storage_.cells() >= detail::kParallelMinCells;
    // first touch by the threads that will use the rows
    const std::size_t n = storage_.cells(), ns = pop_.stride();
    P* a = pop_.src();
    P* b = pop_.two() ? pop_.dst() : nullptr;
#pragma omp parallel for num_threads(threads_) if (parallel_) schedule(static)
    for (long long c = 0; c < static_cast<long long>(n); ++c)
      #pragma GCC unroll 19
      for (int i = 0; i < kQ; ++i) {
        a[i * ns + c] = S::store(T(0), i);
        if (b) b[i * ns + c] = S::store(T(0), i);
      }
  }

  void step() override {
    if (pop_.two()) {
      field_.empty() ? run<Pass::Push, false>() : run<Pass::Push, true>();
      pop_.swap();
    } else if (!swapped_) {
      field_.empty() ? run<Pass::Local, false>() : run<Pass::Local, true>();
      swapped_ = true;
    } else {
      field_.empty() ? run<Pass::Swap, false>() : run<Pass::Swap, true>();
      swapped_ = false;
    }
    ++steps_;
  }

  void save(const StateArchive::Scope& a) const override {
    // Always in the natural layout (slot(i, cell) holds f_i of the cell), whichever the scheme and
    // the step: a checkpoint resumes with either scheme.
    const std::size_t n = storage_.cells();
    const P* f = pop_.src();
    std::vector<std::uint8_t> bytes(kQ * n * sizeof(P));
    if (!swapped_)
      for (int i = 0; i < kQ; ++i) std::memcpy(bytes.data() + i * n * sizeof(P), f + i * pop_.stride(), n * sizeof(P));
    else
      for_each_node([&](int, int, int, std::size_t c) {
        std::size_t at[kQ];
        locate(c, at);
        for (int i = 0; i < kQ; ++i) std::memcpy(bytes.data() + (i * n + c) * sizeof(P), f + at[i], sizeof(P));
      });
    a.put_bytes("populations", std::move(bytes));
    a.put_int("steps", steps_);
    a.put("force_field", field_);
    a.put("rows", std::vector<double>{double(y_begin_), double(y_end_), double(comm().size())});
  }

  void restore(const StateArchive::Scope& a) override {
    // A split lattice continues on the same ranks, each from its own checkpoint (docs/checkpoint.md).
    const std::vector<double> rows = a.has("rows") ? a.doubles("rows", 3)
                                                   : std::vector<double>{0.0, double(spec_.grid.ny), 1.0};
    if (rows[0] != y_begin_ || rows[1] != y_end_ || rows[2] != comm().size())
      throw CheckpointError(fmt::format("checkpoint: it holds the lattice rows {} to {} of {} MPI rank(s); this run holds "
                                        "rows {} to {} of {}: resume on the same number of ranks",
                                        rows[0], rows[1] - 1, rows[2], y_begin_, y_end_ - 1, comm().size()));
    const std::size_t n = storage_.cells();
    const auto& b = a.bytes("populations", kQ * n * sizeof(P));
    const auto& f = a.doubles("force_field");
    if (!f.empty() && f.size() != 3 * storage_.cells())
      throw CheckpointError("checkpoint: the lattice force field does not fit this grid");
    // The step writes every destination population, so the other buffer needs no content; it gets
    // the same values so that nothing depends on what it held.
    for (int i = 0; i < kQ; ++i) {
      std::memcpy(pop_.src() + i * pop_.stride(), b.data() + i * n * sizeof(P), n * sizeof(P));
      if (pop_.two()) std::memcpy(pop_.dst() + i * pop_.stride(), b.data() + i * n * sizeof(P), n * sizeof(P));
    }
    swapped_ = false;
    steps_ = a.integer("steps");
    field_ = f;
  }

  void initialize(const std::function<NodeState(int, int, int)>& state) override {
    const double tau = 1.0 / spec_.relax.omega;
    const std::size_t n = pop_.stride();
    swapped_ = false;
    for (int z = 0; z < storage_.nz; ++z)
      for (int y = y_begin_; y < y_end_; ++y)
        for (int x = 0; x < storage_.nx; ++x) {
          NodeState s = state(x, y, z);
          std::size_t c = cell_of(x, y, z);
          auto f = cell_force(c);
          const auto& u = s.u;
          double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
          double St[3][3];
          for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) St[a][b] = 0.5 * (s.grad[a * 3 + b] + s.grad[b * 3 + a]);
          double trS = St[0][0] + St[1][1] + St[2][2];
          #pragma GCC unroll 19
          for (int i = 0; i < kQ; ++i) {
            double ci[3] = {double(kCx[i]), double(kCy[i]), double(kCz[i])};
            double cu = ci[0] * u[0] + ci[1] * u[1] + ci[2] * u[2];
            double cF = ci[0] * f[0] + ci[1] * f[1] + ci[2] * f[2];
            double cSc = 0;
            for (int a = 0; a < 3; ++a)
              for (int b = 0; b < 3; ++b) cSc += ci[a] * St[a][b] * ci[b];
            double geq = kW[i] * ((s.rho - 1.0) + s.rho * (3 * cu + 4.5 * cu * cu - 1.5 * u2) - 1.5 * cF);
            double gneq = -3.0 * kW[i] * s.rho * tau * (cSc - trS / 3.0);
            pop_.set_g(i * n + c, i, geq + gneq);
          }
        }
  }

  void node(std::size_t c, double& rho, std::array<double, 3>& u) const override {
    std::size_t at[kQ];
    locate(c, at);
    double d = 0, j[3] = {0, 0, 0};
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      double gi = pop_.g(at[i], i);
      d += gi;
      j[0] += kCx[i] * gi;
      j[1] += kCy[i] * gi;
      j[2] += kCz[i] * gi;
    }
    rho = 1.0 + d;
    auto f = cell_force(c);
    for (int a = 0; a < 3; ++a) u[a] = (j[a] + 0.5 * f[a]) / rho;
  }

  void fields_held(const Region& r, std::vector<double>& rho, std::vector<double>& u) const override {
    rho.resize(r.count());
    u.resize(3 * r.count());
    const int nx = r.hi[0] - r.lo[0], ny = r.hi[1] - r.lo[1], nzr = r.hi[2] - r.lo[2];
#pragma omp parallel for collapse(2) num_threads(threads_) if (parallel_) schedule(static)
    for (int z = 0; z < nzr; ++z)
      for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
          std::size_t k = (static_cast<std::size_t>(z) * ny + y) * nx + x;
          std::array<double, 3> v;
          node(cell_of(x + r.lo[0], y + r.lo[1], z + r.lo[2]), rho[k], v);
          for (int a = 0; a < 3; ++a) u[3 * k + a] = v[a];
        }
  }

  LatticeTotals totals() const override {
    // over the rows held (the ghost rows hold no node of this rank)
    const std::size_t row = static_cast<std::size_t>(storage_.nx), rows = static_cast<std::size_t>(y_end_ - y_begin_);
    const std::size_t n = row * rows * static_cast<std::size_t>(storage_.nz);
    double m = 0, px = 0, py = 0, pz = 0, mu2 = 0;
#pragma omp parallel for num_threads(threads_) if (parallel_) schedule(static) reduction(+ : m, px, py, pz) reduction(max : mu2)
    for (long long k = 0; k < static_cast<long long>(n); ++k) {
      const std::size_t zy = static_cast<std::size_t>(k) / row, z = zy / rows, y = zy % rows;
      const std::size_t c = (z * storage_.ny + y + ghost_) * row + static_cast<std::size_t>(k) % row;
      double rho;
      std::array<double, 3> u;
      node(c, rho, u);
      m += rho;
      px += rho * u[0];
      py += rho * u[1];
      pz += rho * u[2];
      double u2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
      if (!(u2 <= mu2)) mu2 = std::isnan(u2) ? INFINITY : u2;
    }
    if (split()) {
      double s[4] = {m, px, py, pz};
      comm().sum(s, 4);
      comm().max(&mu2, 1);
      m = s[0], px = s[1], py = s[2], pz = s[3];
    }
    LatticeTotals t;
    t.mass = m;
    t.momentum = {px, py, pz};
    t.max_u2 = mu2;
    t.finite = std::isfinite(m) && std::isfinite(px) && std::isfinite(py) && std::isfinite(pz) && std::isfinite(mu2);
    return t;
  }

  double population(int i, std::size_t c) const override { return pop_.g(slot(i, c), i) + kW[i]; }
  void set_population(int i, std::size_t c, double f) override { pop_.set_g(slot(i, c), i, f - kW[i]); }
  std::size_t bytes() const override { return pop_.bytes() + field_.size() * sizeof(double); }
  std::size_t halo_bytes() const override {
    // the in-place sweep moves as many per step: a Local step the rows the neighbours' Swap step
    // reads, a Swap step those it wrote into the ghost rows
    return (halo_up_.size() + halo_down_.size()) * static_cast<std::size_t>(storage_.nx) * sizeof(P);
  }

 private:
  /// What a sweep does to a cell. Push: read its own slots in src, write x + c_i's in dst. Local
  /// (in place): read its own slots, write f*_i into its own slot opp(i). Swap (in place, after a
  /// Local step): read the incoming populations from the slots its push would write (there the
  /// neighbours' Local step left them) and write its own there (docs/lbm.md, "Streaming").
  enum class Pass { Push, Local, Swap };

  /// The slot that holds population i of storage cell c now: its own, or after a Local step the slot
  /// that the push of opp(i) out of c writes (the neighbour's f*_opp(d), which a push would have
  /// streamed here).
  std::size_t slot(int i, std::size_t c) const {
    std::size_t at[kQ];
    locate(c, at);
    return at[i];
  }
  void locate(std::size_t c, std::size_t* at) const {
    const Grid& g = storage_;
    const std::size_t n = pop_.stride();
    if (!swapped_) {
      for (int i = 0; i < kQ; ++i) at[i] = i * n + c;
      return;
    }
    const int nx = g.nx, x = static_cast<int>(c % nx), y = static_cast<int>((c / nx) % g.ny),
              z = static_cast<int>(c / (static_cast<std::size_t>(nx) * g.ny));
    if (x >= 1 && x + 1 < nx && z >= 1 && z + 1 < g.nz && (split() || (y >= 1 && y + 1 < g.ny))) {
      const std::ptrdiff_t sy = nx, sz = static_cast<std::ptrdiff_t>(nx) * g.ny;  // no wrap, no z face
      for (int i = 0; i < kQ; ++i) at[i] = opposite(i) * n + c - (kCx[i] + sy * kCy[i] + sz * kCz[i]);
      return;
    }
    for (int i = 0; i < kQ; ++i) {
      const RowLink l = row_link(opposite(i), y, z);
      int xx = x + l.dx;
      xx = xx < 0 ? xx + nx : (xx >= nx ? xx - nx : xx);
      at[i] = l.direction * n + g.index(xx, l.y, l.z);
    }
  }

  /// One cell: load, collide, store (Pass K). `Wrap`: x neighbours may wrap around (first/last column).
  /// In place (Local, Swap) src is unused and dst is the one lattice.
  template <Pass K, bool Wrap, bool Field>
  /// n: the population stride, nf: the force field's (the cells).
  [[gnu::always_inline]] inline void cell(const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t c, int x, int nx,
                   const std::ptrdiff_t* off, const int* dx, const T* corr, T fx, T fy, T fz,
                   const double* __restrict fld, std::size_t nf) const {
    T g[kQ];
    auto at = [&](int i) {
      int xx = x + dx[i];
      if constexpr (Wrap) xx = xx < 0 ? xx + nx : (xx >= nx ? xx - nx : xx);
      return off[i] + xx;
    };
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      if constexpr (K == Pass::Push) g[i] = S::load(src[i * n + c], i);
      else if constexpr (K == Pass::Local) g[i] = S::load(dst[i * n + c], i);
      else g[opposite(i)] = S::load(dst[at(i)], opposite(i));
    }
    if constexpr (Field) {
      fx += static_cast<T>(fld[c]);
      fy += static_cast<T>(fld[nf + c]);
      fz += static_cast<T>(fld[2 * nf + c]);
    }
    op_(g, fx, fy, fz);
    // The Local step adds the link's correction where the push adds it: the stored value is the same.
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      if constexpr (K == Pass::Local) dst[opposite(i) * n + c] = S::store(g[i] + corr[i], i);
      else dst[at(i)] = S::store(g[i] + corr[i], i);
    }
  }

  /// The columns 1 .. nx-2 of one row (no x wrap): a SIMD loop over x.
  template <Pass K, bool Field>
  [[gnu::always_inline]] inline void interior_body(const P* __restrict src, P* __restrict dst, std::size_t n,
                                                   std::size_t row, int nx, const std::ptrdiff_t* off, const int* dx,
                                                   const T* corr, T fx, T fy, T fz, const double* __restrict fld,
                                                   std::size_t nf) const {
#pragma omp simd
    for (int x = 1; x < nx - 1; ++x)
      cell<K, false, Field>(src, dst, n, row + x, x, nx, off, dx, corr, fx, fy, fz, fld, nf);
  }
  template <Pass K, bool Field>
  void interior(const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t row, int nx,
                const std::ptrdiff_t* off, const int* dx, const T* corr, T fx, T fy, T fz,
                const double* __restrict fld, std::size_t nf) const {
    interior_body<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
  }
  /// The same compiled for AVX2 + FMA, chosen at run time when the CPU has them.
  template <Pass K, bool Field>
  __attribute__((target("avx2,fma"))) void interior_avx2(const P* __restrict src, P* __restrict dst, std::size_t n,
                                                        std::size_t row, int nx, const std::ptrdiff_t* off,
                                                        const int* dx, const T* corr, T fx, T fy, T fz,
                                                        const double* __restrict fld, std::size_t nf) const {
    interior_body<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
  }

  /// And for AVX-512 (512-bit vectors).
  template <Pass K, bool Field>
  __attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma,prefer-vector-width=512"))) void interior_avx512(
      const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t row, int nx, const std::ptrdiff_t* off,
      const int* dx, const T* corr, T fx, T fy, T fz, const double* __restrict fld, std::size_t nf) const {
    interior_body<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
  }

  template <Pass K, bool Field>
  void run() {
    const P* src = K == Pass::Push ? pop_.src() : nullptr;
    P* dst = pop_.dst();
    const double* fld = field_.empty() ? nullptr : field_.data();
    const int first = ghost_, last = ghost_ + (y_end_ - y_begin_);  // the rows held: [first, last)
    if (!split()) return sweep<K, Field>(src, dst, fld, first, last);
    // Split over ranks: the rows next to the neighbours first, then their halo travels while the
    // interior is swept (docs/lbm.md, "Across machines with MPI"). Push and Swap send what they
    // wrote into the ghost rows; a Local step sends the populations its first and last rows hold for
    // the neighbours, which the next Swap step of the neighbours reads from their ghost rows.
    sweep<K, Field>(src, dst, fld, first, first + 1);
    if (last - 1 > first) sweep<K, Field>(src, dst, fld, last - 1, last);
    const Grid& g = storage_;
    const HaloPlan plan = K == Pass::Local ? HaloPlan{&halo_down_, g.ny - 2, 0, &halo_up_, 1, g.ny - 1}
                                           : HaloPlan{&halo_up_, g.ny - 1, 1, &halo_down_, 0, g.ny - 2};
    start_halo(dst, plan);
    if (last - 1 > first + 1) sweep<K, Field>(src, dst, fld, first + 1, last - 1);
    finish_halo(dst, plan);
  }

  /// The rows the halo exchange moves: `up` (direction, z) of storage row up_from, sent to the upper
  /// neighbour, which puts them into its row up_into; the same for `down`. The lists and rows are
  /// the same on every rank.
  struct HaloPlan {
    const std::vector<HaloRow>* up;
    int up_from, up_into;
    const std::vector<HaloRow>* down;
    int down_from, down_into;
  };

  /// Pack the rows of the plan and send them to the neighbours.
  void start_halo(const P* f, const HaloPlan& h) {
    const Grid& g = storage_;
    const std::size_t n = pop_.stride(), nx = static_cast<std::size_t>(g.nx);
    auto pack = [&](const std::vector<HaloRow>& list, int row, std::vector<P>& buf) {
      buf.resize(list.size() * nx);
      for (std::size_t k = 0; k < list.size(); ++k)
        std::memcpy(buf.data() + k * nx, f + list[k].direction * n + g.index(0, row, list[k].z), nx * sizeof(P));
    };
    pack(*h.up, h.up_from, send_up_);
    pack(*h.down, h.down_from, send_down_);
    recv_from_lower_.resize(send_up_.size());
    recv_from_upper_.resize(send_down_.size());
    const Slab& sl = spec_.slab;
    comm().start_exchange({{sl.upper, kTagUp, send_up_.data(), send_up_.size() * sizeof(P)},
                           {sl.lower, kTagDown, send_down_.data(), send_down_.size() * sizeof(P)}},
                          {{sl.lower, kTagUp, recv_from_lower_.data(), recv_from_lower_.size() * sizeof(P)},
                           {sl.upper, kTagDown, recv_from_upper_.data(), recv_from_upper_.size() * sizeof(P)}});
  }

  /// Wait for the neighbours' halo and put it into the rows of the plan.
  void finish_halo(P* f, const HaloPlan& h) {
    comm().finish_exchange();
    const Grid& g = storage_;
    const std::size_t n = pop_.stride(), nx = static_cast<std::size_t>(g.nx);
    auto unpack = [&](const std::vector<HaloRow>& list, int row, const std::vector<P>& buf) {
      for (std::size_t k = 0; k < list.size(); ++k)
        std::memcpy(f + list[k].direction * n + g.index(0, row, list[k].z), buf.data() + k * nx, nx * sizeof(P));
    };
    unpack(*h.up, h.up_into, recv_from_lower_);
    unpack(*h.down, h.down_into, recv_from_upper_);
  }

  /// Pass K over the storage rows y_lo .. y_hi - 1 (all z).
  template <Pass K, bool Field>
  void sweep(const P* __restrict src, P* __restrict dst, const double* fld, int y_lo, int y_hi) {
    const Grid g = storage_;
    const std::size_t n = pop_.stride(), nf = g.cells();
    const int nx = g.nx, nz = g.nz;
#pragma omp parallel for collapse(2) num_threads(threads_) if (parallel_) schedule(static)
    for (int z = 0; z < nz; ++z)
      for (int y = y_lo; y < y_hi; ++y) {
        std::ptrdiff_t off[kQ];
        int dx[kQ];
        T corr[kQ];
        const std::size_t row = g.index(0, y, z);
        #pragma GCC unroll 19
        for (int i = 0; i < kQ; ++i) {
          const RowLink l = row_link(i, y, z);
          off[i] = static_cast<std::ptrdiff_t>(l.direction * n + g.index(0, l.y, l.z));
          dx[i] = l.dx;
          corr[i] = static_cast<T>(l.correction);
        }
        T fx = static_cast<T>(uniform_force_[0]), fy = static_cast<T>(uniform_force_[1]),
          fz = static_cast<T>(uniform_force_[2]);
        if (!layer_force_.empty()) {
          fx = static_cast<T>(uniform_force_[0] + layer_force_[z][0]);
          fy = static_cast<T>(uniform_force_[1] + layer_force_[z][1]);
          fz = static_cast<T>(uniform_force_[2] + layer_force_[z][2]);
        }
        if (nx < 3) {
          for (int x = 0; x < nx; ++x)
            cell<K, true, Field>(src, dst, n, row + x, x, nx, off, dx, corr, fx, fy, fz, fld, nf);
          continue;
        }
        cell<K, true, Field>(src, dst, n, row, 0, nx, off, dx, corr, fx, fy, fz, fld, nf);
        if (use_avx512_)
          interior_avx512<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
        else if (use_avx2_)
          interior_avx2<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
        else
          interior<K, Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld, nf);
        cell<K, true, Field>(src, dst, n, row + nx - 1, nx - 1, nx, off, dx, corr, fx, fy, fz, fld, nf);
      }
  }

  static constexpr int kTagUp = 101, kTagDown = 102;
  std::vector<P> send_up_, send_down_, recv_from_lower_, recv_from_upper_;
  Populations<S> pop_;
  Op<T> op_;
  /// In place, after a Local step: the populations sit in the slots the next push would write.
  bool swapped_ = false;
  int threads_ = 1;
  bool use_avx2_ = detail::simd_avx2();
  bool use_avx512_ = detail::simd_avx512();
  /// Small lattices run on one thread: a parallel region costs more than their sweep (and much more
  /// when other processes share the cores).
  bool parallel_ = true;
};

/// The solver of operator Op in the storage spec.precision names.
template <template <class> class Op>
std::unique_ptr<LatticeSolver> make_solver_with(const SolverSpec& spec) {
  switch (spec.precision) {
    case Precision::Double: return std::make_unique<Solver<Deviation<double>, Op>>(spec);
    case Precision::Single: return std::make_unique<Solver<Deviation<float>, Op>>(spec);
    case Precision::SingleNaive: return std::make_unique<Solver<Naive<float>, Op>>(spec);
    case Precision::Half: return std::make_unique<Solver<DeviationHalf, Op>>(spec);
  }
  throw Error("lbm: bad precision");
}

/// Register collision operator Op as `name` (origin from `r`: a plugin's while it registers).
template <template <class> class Op>
void add_collision(const Registries& r, const std::string& name, const std::string& summary) {
  add_collision_factory(r, name, summary, &make_solver_with<Op>);
}

}  // namespace aggflow::lbm
