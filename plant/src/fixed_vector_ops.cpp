// Fixed-length N_Vector operations. See fixed_vector_ops.hpp.
#include "fixed_vector_ops.hpp"

#include <nvector/nvector_serial.h>

#include <cmath>

#include "gpt/plant/model.hpp"

namespace gpt::plant {
namespace {

constexpr int N = kStateCount;

inline double* d(N_Vector v) noexcept { return NV_DATA_S(v); }

// y <- a x + y
inline void axpy(double a, const double* x, double* y) noexcept {
  if (a == 1.0) {
    for (int i = 0; i < N; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (int i = 0; i < N; ++i) y[i] -= x[i];
  } else {
    for (int i = 0; i < N; ++i) y[i] += a * x[i];
  }
}

// z = a x + b y, with the serial implementation's case analysis.
void linear_sum(double a, N_Vector xv, double b, N_Vector yv, N_Vector zv) {
  const double* x = d(xv);
  const double* y = d(yv);
  double* z = d(zv);
  if (b == 1.0 && zv == yv) return axpy(a, x, z);
  if (a == 1.0 && zv == xv) return axpy(b, y, z);
  if (a == 1.0 && b == 1.0) {
    for (int i = 0; i < N; ++i) z[i] = x[i] + y[i];
    return;
  }
  if (a == 1.0 && b == -1.0) {
    for (int i = 0; i < N; ++i) z[i] = x[i] - y[i];
    return;
  }
  if (a == -1.0 && b == 1.0) {
    for (int i = 0; i < N; ++i) z[i] = y[i] - x[i];
    return;
  }
  if (a == 1.0) {  // z = b y + x
    for (int i = 0; i < N; ++i) z[i] = (b * y[i]) + x[i];
    return;
  }
  if (b == 1.0) {  // z = a x + y
    for (int i = 0; i < N; ++i) z[i] = (a * x[i]) + y[i];
    return;
  }
  if (a == -1.0) {  // z = b y - x
    for (int i = 0; i < N; ++i) z[i] = (b * y[i]) - x[i];
    return;
  }
  if (b == -1.0) {  // z = a x - y
    for (int i = 0; i < N; ++i) z[i] = (a * x[i]) - y[i];
    return;
  }
  if (a == b) {
    for (int i = 0; i < N; ++i) z[i] = a * (x[i] + y[i]);
    return;
  }
  if (a == -b) {
    for (int i = 0; i < N; ++i) z[i] = a * (x[i] - y[i]);
    return;
  }
  for (int i = 0; i < N; ++i) z[i] = (a * x[i]) + (b * y[i]);
}

void constant(double c, N_Vector zv) {
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = c;
}

void prod(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double* x = d(xv);
  const double* y = d(yv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = x[i] * y[i];
}

void div(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double* x = d(xv);
  const double* y = d(yv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = x[i] / y[i];
}

void scale(double c, N_Vector xv, N_Vector zv) {
  double* z = d(zv);
  if (zv == xv) {
    for (int i = 0; i < N; ++i) z[i] *= c;
    return;
  }
  const double* x = d(xv);
  if (c == 1.0) {
    for (int i = 0; i < N; ++i) z[i] = x[i];
  } else if (c == -1.0) {
    for (int i = 0; i < N; ++i) z[i] = -x[i];
  } else {
    for (int i = 0; i < N; ++i) z[i] = c * x[i];
  }
}

void abs_(N_Vector xv, N_Vector zv) {
  const double* x = d(xv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = std::fabs(x[i]);
}

void inv(N_Vector xv, N_Vector zv) {
  const double* x = d(xv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = 1.0 / x[i];
}

void add_const(N_Vector xv, double b, N_Vector zv) {
  const double* x = d(xv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = x[i] + b;
}

double dot(N_Vector xv, N_Vector yv) {
  const double* x = d(xv);
  const double* y = d(yv);
  double s = 0.0;
  for (int i = 0; i < N; ++i) s += x[i] * y[i];
  return s;
}

double max_norm(N_Vector xv) {
  const double* x = d(xv);
  double m = 0.0;
  for (int i = 0; i < N; ++i)
    if (std::fabs(x[i]) > m) m = std::fabs(x[i]);
  return m;
}

double wsqr_sum(N_Vector xv, N_Vector wv) {
  const double* x = d(xv);
  const double* w = d(wv);
  double s = 0.0;
  for (int i = 0; i < N; ++i) {
    const double p = x[i] * w[i];
    s += p * p;
  }
  return s;
}

double wrms_norm(N_Vector xv, N_Vector wv) {
  const double s = wsqr_sum(xv, wv) / N;
  return s <= 0.0 ? 0.0 : std::sqrt(s);  // SUNRsqrt
}

double min_(N_Vector xv) {
  const double* x = d(xv);
  double m = x[0];
  for (int i = 1; i < N; ++i)
    if (x[i] < m) m = x[i];
  return m;
}

void compare(double c, N_Vector xv, N_Vector zv) {
  const double* x = d(xv);
  double* z = d(zv);
  for (int i = 0; i < N; ++i) z[i] = std::fabs(x[i]) >= c ? 1.0 : 0.0;
}

sunbooleantype inv_test(N_Vector xv, N_Vector zv) {
  const double* x = d(xv);
  double* z = d(zv);
  sunbooleantype ok = SUNTRUE;
  for (int i = 0; i < N; ++i) {
    if (x[i] == 0.0) ok = SUNFALSE;
    else z[i] = 1.0 / x[i];
  }
  return ok;
}

int linear_combination(int nvec, double* c, N_Vector* X, N_Vector zv) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], zv);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], zv);
    return 0;
  }
  double* z = d(zv);
  if (X[0] == zv && c[0] == 1.0) {
    for (int k = 1; k < nvec; ++k) {
      const double* x = d(X[k]);
      for (int i = 0; i < N; ++i) z[i] += c[k] * x[i];
    }
    return 0;
  }
  if (X[0] == zv) {
    for (int i = 0; i < N; ++i) z[i] *= c[0];
  } else {
    const double* x0 = d(X[0]);
    for (int i = 0; i < N; ++i) z[i] = c[0] * x0[i];
  }
  for (int k = 1; k < nvec; ++k) {
    const double* x = d(X[k]);
    for (int i = 0; i < N; ++i) z[i] += c[k] * x[i];
  }
  return 0;
}

int scale_add_multi(int nvec, double* a, N_Vector xv, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linear_sum(a[0], xv, 1.0, Y[0], Z[0]);
    return 0;
  }
  const double* x = d(xv);
  if (Y == Z) {
    for (int k = 0; k < nvec; ++k) {
      double* y = d(Y[k]);
      for (int i = 0; i < N; ++i) y[i] += a[k] * x[i];
    }
    return 0;
  }
  for (int k = 0; k < nvec; ++k) {
    const double* y = d(Y[k]);
    double* z = d(Z[k]);
    for (int i = 0; i < N; ++i) z[i] = a[k] * x[i] + y[i];
  }
  return 0;
}

}  // namespace

bool use_fixed_vector_ops(N_Vector v) noexcept {
  if (v == nullptr || v->ops == nullptr || N_VGetLength_Serial(v) != N) return false;
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = linear_sum;
  o->nvconst = constant;
  o->nvprod = prod;
  o->nvdiv = div;
  o->nvscale = scale;
  o->nvabs = abs_;
  o->nvinv = inv;
  o->nvaddconst = add_const;
  o->nvdotprod = dot;
  o->nvmaxnorm = max_norm;
  o->nvwrmsnorm = wrms_norm;
  o->nvmin = min_;
  o->nvcompare = compare;
  o->nvinvtest = inv_test;
  o->nvdotprodlocal = dot;
  o->nvmaxnormlocal = max_norm;
  o->nvminlocal = min_;
  o->nvinvtestlocal = inv_test;
  o->nvwsqrsumlocal = wsqr_sum;
  if (o->nvlinearcombination != nullptr) o->nvlinearcombination = linear_combination;
  if (o->nvscaleaddmulti != nullptr) o->nvscaleaddmulti = scale_add_multi;
  return true;
}

}  // namespace gpt::plant
