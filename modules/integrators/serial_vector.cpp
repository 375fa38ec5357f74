#include "modules/integrators/serial_vector.hpp"

#include <cmath>

namespace aggflow::modules {
namespace {

// The operations CVODE, its Newton solver and SPGMR call per step (docs/integrators.md, "Solver").
// The rest (N_VCompare, N_VInvTest, N_VConstrMask, N_VMinQuotient, ...) stay SUNDIALS's own: CVODE
// calls them only with constraints or not per step.

sunindextype len(N_Vector v) { return NV_LENGTH_S(v); }
double* data(N_Vector v) { return NV_DATA_S(v); }

/// sum over i of f(i), in four interleaved partial sums (a fixed order, and vectorisable without
/// reassociation).
template <class F>
double sum4(sunindextype n, F f) {
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  sunindextype i = 0;
  for (; i + 4 <= n; i += 4) s0 += f(i), s1 += f(i + 1), s2 += f(i + 2), s3 += f(i + 3);
  for (; i < n; ++i) s0 += f(i);
  return (s0 + s1) + (s2 + s3);
}

void linear_sum(double a, N_Vector x, double b, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  const sunindextype n = len(z);
  // z may be x or y: element-wise, so no aliasing problem
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b * yd[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

void constant(double c, N_Vector z) {
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = c;
}

void prod(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] * yd[i];
}

void div(N_Vector x, N_Vector y, N_Vector z) {
  const double *xd = data(x), *yd = data(y);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] / yd[i];
}

void scale(double c, N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = c * xd[i];
}

void abs_value(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = std::fabs(xd[i]);
}

void inv(N_Vector x, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = 1.0 / xd[i];
}

void add_const(N_Vector x, double b, N_Vector z) {
  const double* xd = data(x);
  double* zd = data(z);
  for (sunindextype i = 0, n = len(z); i < n; ++i) zd[i] = xd[i] + b;
}

double dot(N_Vector x, N_Vector y) {
  const double *xd = data(x), *yd = data(y);
  return sum4(len(x), [&](sunindextype i) { return xd[i] * yd[i]; });
}

double max_norm(N_Vector x) {
  const double* xd = data(x);
  double m = 0.0;
  for (sunindextype i = 0, n = len(x); i < n; ++i) m = std::fmax(m, std::fabs(xd[i]));
  return m;
}

double wsqr_sum(N_Vector x, N_Vector w) {
  const double *xd = data(x), *wd = data(w);
  return sum4(len(x), [&](sunindextype i) {
    const double p = xd[i] * wd[i];
    return p * p;
  });
}

double wrms_norm(N_Vector x, N_Vector w) { return std::sqrt(wsqr_sum(x, w) / double(len(x))); }

double wsqr_sum_mask(N_Vector x, N_Vector w, N_Vector id) {
  const double *xd = data(x), *wd = data(w), *idd = data(id);
  return sum4(len(x), [&](sunindextype i) {
    const double p = idd[i] > 0.0 ? xd[i] * wd[i] : 0.0;
    return p * p;
  });
}

double wrms_norm_mask(N_Vector x, N_Vector w, N_Vector id) {
  return std::sqrt(wsqr_sum_mask(x, w, id) / double(len(x)));
}

// z = sum c[k] X[k]; z may be X[0]
int linear_combination(int m, double* c, N_Vector* X, N_Vector z) {
  double* zd = data(z);
  const sunindextype n = len(z);
  const double* x0 = data(X[0]);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c[0] * x0[i];
  int k = 1;
  for (; k + 2 <= m; k += 2) {  // two vectors per pass: half the traffic on z
    const double *xa = data(X[k]), *xb = data(X[k + 1]);
    const double ca = c[k], cb = c[k + 1];
    for (sunindextype i = 0; i < n; ++i) zd[i] += ca * xa[i] + cb * xb[i];
  }
  for (; k < m; ++k) {
    const double* xk = data(X[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] += c[k] * xk[i];
  }
  return 0;
}

// Z[k] = a[k] x + Y[k]
int scale_add_multi(int m, double* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const double* xd = data(x);
  const sunindextype n = len(x);
  for (int k = 0; k < m; ++k) {
    const double* yd = data(Y[k]);
    double* zd = data(Z[k]);
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}

int dot_multi(int m, N_Vector x, N_Vector* Y, double* d) {
  for (int k = 0; k < m; ++k) d[k] = dot(x, Y[k]);
  return 0;
}

N_Vector clone(N_Vector w);

void install(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvclone = clone;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs_value;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot;
  o->nvdotprodlocal = dot;
  o->nvmaxnorm = max_norm;
  o->nvmaxnormlocal = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvwrmsnormmask = wrms_norm_mask;
  o->nvwsqrsumlocal = wsqr_sum;
  o->nvwsqrsummasklocal = wsqr_sum_mask;
  o->nvlinearcombination = linear_combination;
  o->nvscaleaddmulti = scale_add_multi;
  o->nvdotprodmulti = dot_multi;
  o->nvdotprodmultilocal = dot_multi;
}

// N_VClone_Serial copies w's operations (N_VCopyOps); installing them again does not rely on it.
N_Vector clone(N_Vector w) {
  N_Vector v = N_VClone_Serial(w);
  if (v) install(v);
  return v;
}

}  // namespace

N_Vector new_serial_vector(sunindextype n, SUNContext ctx) {
  N_Vector v = N_VNew_Serial(n, ctx);
  if (v) install(v);
  return v;
}

}  // namespace aggflow::modules
