// The optimised operations of the overdamped integrator's SUNDIALS vectors (serial_vector.hpp)
// against SUNDIALS's own serial ones: element-wise bit for bit, reductions to rounding.
#include "modules/integrators/serial_vector.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <vector>

using namespace aggflow::modules;

TEST_CASE("serial_vector: the fast operations give the serial ones' results", "[overdamped]") {
  SUNContext ctx = nullptr;
  REQUIRE(SUNContext_Create(nullptr, &ctx) == 0);
  const sunindextype n = 887;  // not a multiple of 4: the tail of the partial sums
  N_Vector f[4], s[4];
  std::mt19937 g(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int k = 0; k < 4; ++k) {
    f[k] = k == 0 ? new_serial_vector(n, ctx) : N_VClone(f[0]);  // clones keep the operations
    s[k] = N_VNew_Serial(n, ctx);
    for (sunindextype i = 0; i < n; ++i) NV_Ith_S(f[k], i) = NV_Ith_S(s[k], i) = u(g) + (k == 2 ? 3.0 : 0.0);
  }
  REQUIRE(f[1]->ops->nvdotprod == f[0]->ops->nvdotprod);
  REQUIRE(f[0]->ops->nvdotprod != s[0]->ops->nvdotprod);
  const auto same = [&](int k) {
    for (sunindextype i = 0; i < n; ++i)
      if (NV_Ith_S(f[k], i) != NV_Ith_S(s[k], i)) return false;
    return true;
  };
  const auto both = [&](auto op) { op(f), op(s); };
  both([](N_Vector* v) { N_VLinearSum(0.3, v[0], -1.7, v[1], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VLinearSum(1.0, v[0], 1.0, v[1], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VLinearSum(1.0, v[3], -0.25, v[1], v[3]); });  // in place
  CHECK(same(3));
  both([](N_Vector* v) { N_VScale(-0.7, v[0], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VProd(v[0], v[1], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VDiv(v[0], v[2], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VInv(v[2], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VAbs(v[0], v[3]); });
  CHECK(same(3));
  both([](N_Vector* v) { N_VAddConst(v[0], 0.125, v[3]); });
  CHECK(same(3));
  double c[3] = {0.5, -1.25, 2.0};
  both([&](N_Vector* v) { N_VLinearCombination(3, c, v, v[3]); });
  for (sunindextype i = 0; i < n; ++i)  // one pass over two vectors: same terms, another order
    CHECK(NV_Ith_S(f[3], i) == Approx(NV_Ith_S(s[3], i)).epsilon(1e-14).margin(1e-14));
  N_Vector fy[2] = {f[1], f[2]}, fz[2] = {f[3], f[2]}, sy[2] = {s[1], s[2]}, sz[2] = {s[3], s[2]};
  N_VScaleAddMulti(2, c, f[0], fy, fz), N_VScaleAddMulti(2, c, s[0], sy, sz);
  CHECK(same(3));
  CHECK(same(2));
  CHECK(N_VDotProd(f[0], f[1]) == Approx(N_VDotProd(s[0], s[1])).epsilon(1e-13));
  CHECK(N_VWrmsNorm(f[0], f[1]) == Approx(N_VWrmsNorm(s[0], s[1])).epsilon(1e-14));
  CHECK(N_VWrmsNormMask(f[0], f[1], f[0]) == Approx(N_VWrmsNormMask(s[0], s[1], s[0])).epsilon(1e-14));
  CHECK(N_VMaxNorm(f[0]) == N_VMaxNorm(s[0]));
  double df[2], ds[2];
  N_VDotProdMulti(2, f[0], fy, df), N_VDotProdMulti(2, s[0], sy, ds);
  CHECK(df[0] == Approx(ds[0]).epsilon(1e-13));
  CHECK(df[1] == Approx(ds[1]).epsilon(1e-13));
  for (int k = 0; k < 4; ++k) N_VDestroy(f[k]), N_VDestroy(s[k]);
  SUNContext_Free(&ctx);
}
