// Fixed-length N_Vector operations. See fixed_size_ops.hpp.
#include "fixed_size_ops.hpp"

#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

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

// SUNDlsMat_denseGETRF at n = m = N: column-oriented LU with partial
// pivoting, multipliers stored below the diagonal; 0, or k + 1 when the k-th
// pivot is zero.
sunindextype lu_factor(double** a, sunindextype* p) {
  for (int k = 0; k < N; ++k) {
    double* col_k = a[k];
    int l = k;
    for (int i = k + 1; i < N; ++i)
      if (std::fabs(col_k[i]) > std::fabs(col_k[l])) l = i;
    p[k] = l;
    if (col_k[l] == 0.0) return k + 1;
    if (l != k) {
      for (int i = 0; i < N; ++i) {
        const double t = a[i][l];
        a[i][l] = a[i][k];
        a[i][k] = t;
      }
    }
    const double mult = 1.0 / col_k[k];
    for (int i = k + 1; i < N; ++i) col_k[i] *= mult;
    for (int j = k + 1; j < N; ++j) {
      double* col_j = a[j];
      const double a_kj = col_j[k];
      if (a_kj != 0.0) {
        for (int i = k + 1; i < N; ++i) col_j[i] -= a_kj * col_k[i];
      }
    }
  }
  return 0;
}

// SUNDlsMat_denseGETRS at n = N: permute, L y = b, U x = y, in place.
void lu_solve(double** a, const sunindextype* p, double* b) {
  for (int k = 0; k < N; ++k) {
    const sunindextype pk = p[k];
    if (pk != k) {
      const double t = b[k];
      b[k] = b[pk];
      b[pk] = t;
    }
  }
  for (int k = 0; k < N - 1; ++k) {
    const double* col_k = a[k];
    for (int i = k + 1; i < N; ++i) b[i] -= col_k[i] * b[k];
  }
  for (int k = N - 1; k > 0; --k) {
    const double* col_k = a[k];
    b[k] /= col_k[k];
    for (int i = 0; i < k; ++i) b[i] -= col_k[i] * b[k];
  }
  b[0] /= a[0][0];
}

SUNLinearSolverContent_Dense content(SUNLinearSolver s) {
  return static_cast<SUNLinearSolverContent_Dense>(s->content);
}

// SUNLinSolSetup_Dense's contract: the factorisation's flag is kept as the
// last flag; a zero pivot is SUNLS_LUFACT_FAIL.
int dense_setup(SUNLinearSolver s, SUNMatrix A) {
  if (A == nullptr || s == nullptr) return SUNLS_MEM_NULL;
  if (SUNMatGetID(A) != SUNMATRIX_DENSE) {
    content(s)->last_flag = SUNLS_ILL_INPUT;
    return SUNLS_ILL_INPUT;
  }
  const sunindextype flag = lu_factor(SUNDenseMatrix_Cols(A), content(s)->pivots);
  content(s)->last_flag = flag;
  return flag > 0 ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
}

// SUNLinSolSolve_Dense's contract: x = A⁻¹ b with the factors of setup.
int dense_solve(SUNLinearSolver s, SUNMatrix A, N_Vector x, N_Vector b, double /*tol*/) {
  if (A == nullptr || s == nullptr || x == nullptr || b == nullptr) return SUNLS_MEM_NULL;
  double* xd = d(x);
  if (x != b) {
    const double* bd = d(b);
    for (int i = 0; i < N; ++i) xd[i] = bd[i];
  }
  lu_solve(SUNDenseMatrix_Cols(A), content(s)->pivots, xd);
  content(s)->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

}  // namespace

bool use_fixed_dense_solver(SUNLinearSolver s) noexcept {
  if (s == nullptr || s->ops == nullptr || s->ops->setup == nullptr || s->content == nullptr ||
      SUNLinSolGetType(s) != SUNLINEARSOLVER_DIRECT || content(s)->N != N)
    return false;
  s->ops->setup = dense_setup;
  s->ops->solve = dense_solve;
  return true;
}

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
