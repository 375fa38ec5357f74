#pragma once
// The lattice kernel (docs/lbm.md): Solver<Storage, Op>, the LatticeSolver of one storage policy
// (lattice.hpp) and one collision operator (collision.hpp), and add_collision<Op>, which registers an
// operator under a name (lattice_registry.hpp). Include it only to register an operator: each
// operator compiles its own kernels (four storages, each with SSE2, AVX2 and AVX-512 variants of
// the row loop); the operator's call is inlined into the cell loop, so the only virtual call is
// LatticeSolver::step, once per lattice step.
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
  explicit Solver(const SolverSpec& spec) : LatticeSolver(spec), pop_(storage()), op_(spec.relax) {
    threads_ = spec.threads > 0 ? spec.threads : omp_get_max_threads();
    parallel_ = threads_ > 1 && storage_.cells() >= detail::kParallelMinCells;
    // first touch by the threads that will use the rows
    const std::size_t n = storage_.cells();
    P* a = pop_.src();
    P* b = pop_.dst();
#pragma omp parallel for num_threads(threads_) if (parallel_) schedule(static)
    for (long long c = 0; c < static_cast<long long>(n); ++c)
      #pragma GCC unroll 19
      for (int i = 0; i < kQ; ++i) {
        a[i * n + c] = S::store(T(0), i);
        b[i * n + c] = S::store(T(0), i);
      }
  }

  void step() override {
    if (field_.empty())
      run<false>();
    else
      run<true>();
    pop_.swap();
    ++steps_;
  }

  void save(const StateArchive::Scope& a) const override {
    const std::size_t n = kQ * storage_.cells() * sizeof(P);
    const auto* b = reinterpret_cast<const std::uint8_t*>(pop_.src());
    a.put_bytes("populations", std::vector<std::uint8_t>(b, b + n));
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
    const std::size_t n = kQ * storage_.cells() * sizeof(P);
    const auto& b = a.bytes("populations", n);
    const auto& f = a.doubles("force_field");
    if (!f.empty() && f.size() != 3 * storage_.cells())
      throw CheckpointError("checkpoint: the lattice force field does not fit this grid");
    // The step writes every destination population, so the other buffer needs no content; it gets
    // the same values so that nothing depends on what it held.
    std::memcpy(pop_.src(), b.data(), n);
    std::memcpy(pop_.dst(), b.data(), n);
    steps_ = a.integer("steps");
    field_ = f;
  }

  void initialize(const std::function<NodeState(int, int, int)>& state) override {
    const double tau = 1.0 / spec_.relax.omega;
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
            pop_.set_g(i, c, geq + gneq);
          }
        }
  }

  void node(std::size_t c, double& rho, std::array<double, 3>& u) const override {
    double d = 0, j[3] = {0, 0, 0};
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      double gi = pop_.g(i, c);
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
    // over the rows held (the ghost rows hold nothing between steps)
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

  double population(int i, std::size_t c) const override { return pop_.g(i, c) + kW[i]; }
  void set_population(int i, std::size_t c, double f) override { pop_.set_g(i, c, f - kW[i]); }
  std::size_t bytes() const override { return pop_.bytes() + field_.size() * sizeof(double); }
  std::size_t halo_bytes() const override {
    return (halo_up_.size() + halo_down_.size()) * static_cast<std::size_t>(storage_.nx) * sizeof(P);
  }

 private:
  /// One cell: load, collide, stream. `Wrap`: x neighbours may wrap around (first/last column).
  template <bool Wrap, bool Field>
  [[gnu::always_inline]] inline void cell(const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t c, int x, int nx,
                   const std::ptrdiff_t* off, const int* dx, const T* corr, T fx, T fy, T fz,
                   const double* __restrict fld) const {
    T g[kQ];
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) g[i] = S::load(src[i * n + c], i);
    if constexpr (Field) {
      fx += static_cast<T>(fld[c]);
      fy += static_cast<T>(fld[n + c]);
      fz += static_cast<T>(fld[2 * n + c]);
    }
    op_(g, fx, fy, fz);
    #pragma GCC unroll 19
    for (int i = 0; i < kQ; ++i) {
      int xx = x + dx[i];
      if constexpr (Wrap) xx = xx < 0 ? xx + nx : (xx >= nx ? xx - nx : xx);
      dst[off[i] + xx] = S::store(g[i] + corr[i], i);
    }
  }

  /// The columns 1 .. nx-2 of one row (no x wrap): a SIMD loop over x.
  template <bool Field>
  [[gnu::always_inline]] inline void interior_body(const P* __restrict src, P* __restrict dst, std::size_t n,
                                                   std::size_t row, int nx, const std::ptrdiff_t* off, const int* dx,
                                                   const T* corr, T fx, T fy, T fz, const double* __restrict fld) const {
#pragma omp simd
    for (int x = 1; x < nx - 1; ++x) cell<false, Field>(src, dst, n, row + x, x, nx, off, dx, corr, fx, fy, fz, fld);
  }
  template <bool Field>
  void interior(const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t row, int nx,
                const std::ptrdiff_t* off, const int* dx, const T* corr, T fx, T fy, T fz,
                const double* __restrict fld) const {
    interior_body<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
  }
  /// The same compiled for AVX2 + FMA, chosen at run time when the CPU has them.
  template <bool Field>
  __attribute__((target("avx2,fma"))) void interior_avx2(const P* __restrict src, P* __restrict dst, std::size_t n,
                                                        std::size_t row, int nx, const std::ptrdiff_t* off,
                                                        const int* dx, const T* corr, T fx, T fy, T fz,
                                                        const double* __restrict fld) const {
    interior_body<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
  }

  /// And for AVX-512 (512-bit vectors).
  template <bool Field>
  __attribute__((target("avx512f,avx512vl,avx512dq,avx2,fma,prefer-vector-width=512"))) void interior_avx512(
      const P* __restrict src, P* __restrict dst, std::size_t n, std::size_t row, int nx, const std::ptrdiff_t* off,
      const int* dx, const T* corr, T fx, T fy, T fz, const double* __restrict fld) const {
    interior_body<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
  }

  template <bool Field>
  void run() {
    const P* __restrict src = pop_.src();
    P* __restrict dst = pop_.dst();
    const double* fld = field_.empty() ? nullptr : field_.data();
    const int first = ghost_, last = ghost_ + (y_end_ - y_begin_);  // the rows held: [first, last)
    if (!split()) return sweep<Field>(src, dst, fld, first, last);
    // Split over ranks: the rows next to the neighbours first, then their halo travels while the
    // interior is swept (docs/lbm.md, "Across machines with MPI").
    sweep<Field>(src, dst, fld, first, first + 1);
    if (last - 1 > first) sweep<Field>(src, dst, fld, last - 1, last);
    start_halo(dst);
    if (last - 1 > first + 1) sweep<Field>(src, dst, fld, first + 1, last - 1);
    finish_halo(dst, first, last);
  }

  /// Pack the populations the rows held pushed into the ghost rows and send them to the neighbours.
  void start_halo(const P* dst) {
    const Grid& g = storage_;
    const std::size_t n = g.cells(), nx = static_cast<std::size_t>(g.nx);
    auto pack = [&](const std::vector<HaloRow>& list, int ghost_row, std::vector<P>& buf) {
      buf.resize(list.size() * nx);
      for (std::size_t k = 0; k < list.size(); ++k)
        std::memcpy(buf.data() + k * nx, dst + list[k].direction * n + g.index(0, ghost_row, list[k].z), nx * sizeof(P));
    };
    pack(halo_up_, g.ny - 1, send_up_);
    pack(halo_down_, 0, send_down_);
    recv_from_lower_.resize(send_up_.size());
    recv_from_upper_.resize(send_down_.size());
    const Slab& sl = spec_.slab;
    comm().start_exchange({{sl.upper, kTagUp, send_up_.data(), send_up_.size() * sizeof(P)},
                           {sl.lower, kTagDown, send_down_.data(), send_down_.size() * sizeof(P)}},
                          {{sl.lower, kTagUp, recv_from_lower_.data(), recv_from_lower_.size() * sizeof(P)},
                           {sl.upper, kTagDown, recv_from_upper_.data(), recv_from_upper_.size() * sizeof(P)}});
  }

  /// Wait for the neighbours' halo and put it into the first and last rows held.
  void finish_halo(P* dst, int first, int last) {
    comm().finish_exchange();
    const Grid& g = storage_;
    const std::size_t n = g.cells(), nx = static_cast<std::size_t>(g.nx);
    auto unpack = [&](const std::vector<HaloRow>& list, int row, const std::vector<P>& buf) {
      for (std::size_t k = 0; k < list.size(); ++k)
        std::memcpy(dst + list[k].direction * n + g.index(0, row, list[k].z), buf.data() + k * nx, nx * sizeof(P));
    };
    unpack(halo_up_, first, recv_from_lower_);
    unpack(halo_down_, last - 1, recv_from_upper_);
  }

  /// Collide and stream the storage rows y_lo .. y_hi - 1 (all z).
  template <bool Field>
  void sweep(const P* __restrict src, P* __restrict dst, const double* fld, int y_lo, int y_hi) {
    const Grid g = storage_;
    const std::size_t n = g.cells();
    const BoundarySpec& bs = spec_.boundary;
    const LatticeBoundary& boundary = *boundary_;
    const int nx = g.nx, ny = g.ny, nz = g.nz;
    const bool wrap_y = !split();
#pragma omp parallel for collapse(2) num_threads(threads_) if (parallel_) schedule(static)
    for (int z = 0; z < nz; ++z)
      for (int y = y_lo; y < y_hi; ++y) {
        std::ptrdiff_t off[kQ];
        int dx[kQ];
        T corr[kQ];
        const std::size_t row = g.index(0, y, z);
        #pragma GCC unroll 19
        for (int i = 0; i < kQ; ++i) {
          int yy = y + kCy[i];
          if (wrap_y) yy = yy < 0 ? yy + ny : (yy >= ny ? yy - ny : yy);
          const int zz = z + kCz[i];
          if (zz < 0 || zz >= nz) {
            const BoundaryLink l = boundary.link(i, y, yy, z, zz, g, bs);
            off[i] = static_cast<std::ptrdiff_t>(l.direction * n + g.index(0, l.y, l.z));
            dx[i] = l.shift_x ? kCx[i] : 0;
            corr[i] = static_cast<T>(l.correction);
          } else {
            off[i] = static_cast<std::ptrdiff_t>(i * n + g.index(0, yy, zz));
            dx[i] = kCx[i];
            corr[i] = T(0);
          }
        }
        T fx = static_cast<T>(uniform_force_[0]), fy = static_cast<T>(uniform_force_[1]),
          fz = static_cast<T>(uniform_force_[2]);
        if (!layer_force_.empty()) {
          fx = static_cast<T>(uniform_force_[0] + layer_force_[z][0]);
          fy = static_cast<T>(uniform_force_[1] + layer_force_[z][1]);
          fz = static_cast<T>(uniform_force_[2] + layer_force_[z][2]);
        }
        if (nx < 3) {
          for (int x = 0; x < nx; ++x) cell<true, Field>(src, dst, n, row + x, x, nx, off, dx, corr, fx, fy, fz, fld);
          continue;
        }
        cell<true, Field>(src, dst, n, row, 0, nx, off, dx, corr, fx, fy, fz, fld);
        if (use_avx512_)
          interior_avx512<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
        else if (use_avx2_)
          interior_avx2<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
        else
          interior<Field>(src, dst, n, row, nx, off, dx, corr, fx, fy, fz, fld);
        cell<true, Field>(src, dst, n, row + nx - 1, nx - 1, nx, off, dx, corr, fx, fy, fz, fld);
      }
  }

  static constexpr int kTagUp = 101, kTagDown = 102;
  std::vector<P> send_up_, send_down_, recv_from_lower_, recv_from_upper_;
  Populations<S> pop_;
  Op<T> op_;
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
