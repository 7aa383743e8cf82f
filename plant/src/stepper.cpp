// CVODE stepping of the plant model. See gpt/plant/stepper.hpp.
#include "gpt/plant/stepper.hpp"

#include "fixed_size_ops.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gpt::plant {

// BDF order cap: orders 1–3 keep a wide stability region for the lightly
// damped cable–spool mode (orders 4–5 are far from A-stable) and took ~7 %
// fewer steps than the default 5 in the benchmark (docs/plant.md §Stepping).
constexpr int kMaxOrder = 3;

struct Stepper::Impl {
  SUNContext ctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  const ModelParams* p = nullptr;
  const ModelInput* u = nullptr;
  ModelInput u_init;  // input used before the first advance
  StepperStats acc;   // counters accumulated over re-inits (CVodeReInit resets CVODE's)

  static int rhs(sunrealtype t, N_Vector y, N_Vector yd, void* ud) {
    auto* self = static_cast<Impl*>(ud);
    derivative(t, N_VGetArrayPointer(y), *self->u, *self->p, N_VGetArrayPointer(yd));
    return 0;
  }
  static void silent(int, const char*, const char*, char*, void*) {}

  // Difference-quotient Jacobian with CVODE's work vectors: CVODE's own
  // cvLsDenseDQJac clones an N_Vector (a heap allocation) on every call,
  // which the control thread must not do.
  double at_scale[kStateCount] = {};
  static int jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* ud, N_Vector tmp1, N_Vector tmp2,
                 N_Vector /*tmp3*/) {
    auto* self = static_cast<Impl*>(ud);
    const double* yp = N_VGetArrayPointer(y);
    const double* f0 = N_VGetArrayPointer(fy);
    double* yw = N_VGetArrayPointer(tmp1);
    double* f1 = N_VGetArrayPointer(tmp2);
    for (int k = 0; k < kStateCount; ++k) yw[k] = yp[k];
    constexpr double kSqrtEps = 1.4901161193847656e-08;
    for (int j = 0; j < kStateCount; ++j) {
      const double inc = kSqrtEps * std::max(std::fabs(yp[j]), self->at_scale[j]);
      yw[j] = yp[j] + inc;
      derivative(t, yw, *self->u, *self->p, f1);
      double* col = SUNDenseMatrix_Column(J, j);
      for (int k = 0; k < kStateCount; ++k) col[k] = (f1[k] - f0[k]) / inc;
      yw[j] = yp[j];
      ++self->jac_rhs;
    }
    return 0;
  }
  std::uint64_t jac_rhs = 0;

  void harvest() {
    long nf = 0, nfl = 0, ns = 0;
    CVodeGetNumRhsEvals(mem, &nf);
    CVodeGetNumLinRhsEvals(mem, &nfl);
    CVodeGetNumSteps(mem, &ns);
    acc.rhs_evals += static_cast<std::uint64_t>(nf + nfl) + jac_rhs;
    jac_rhs = 0;
    acc.steps += static_cast<std::uint64_t>(ns);
  }

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (abstol) N_VDestroy(abstol);
    if (ctx) SUNContext_Free(&ctx);
  }
};

Stepper::Stepper(const ModelParams& p, double t0, const StateVec& x0, double rtol) : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.p = &p;
  m.u = &m.u_init;
  x_ = x0;
  t_ = t0;
  if (SUNContext_Create(nullptr, &m.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  m.y = N_VNew_Serial(kStateCount, m.ctx);
  if (m.y) N_VEnableFusedOps_Serial(m.y, SUNTRUE);
  m.abstol = N_VNew_Serial(kStateCount, m.ctx);
  if (!m.y || !m.abstol) throw std::runtime_error("N_VNew_Serial failed");
  // CVODE's work vectors are clones of y and carry its operations table.
  if (!use_fixed_vector_ops(m.y) || !use_fixed_vector_ops(m.abstol))
    throw std::runtime_error("fixed-length vector operations: unexpected vector length");
  double* yp = N_VGetArrayPointer(m.y);
  for (int k = 0; k < kStateCount; ++k) yp[k] = x0[k];
  double* at = N_VGetArrayPointer(m.abstol);
  at[kTheta] = 1e-6;        // rad
  at[kOmega] = 1e-4;        // rad/s
  at[kPos] = 1e-7;          // m
  at[kVel] = 1e-6;          // m/s
  at[kField] = 1e-6;        // N·m
  m.mem = CVodeCreate(CV_BDF, m.ctx);
  if (!m.mem) throw std::runtime_error("CVodeCreate failed");
  if (CVodeInit(m.mem, Impl::rhs, t0, m.y) != CV_SUCCESS) throw std::runtime_error("CVodeInit failed");
  CVodeSetErrHandlerFn(m.mem, Impl::silent, nullptr);
  CVodeSVtolerances(m.mem, rtol, m.abstol);
  CVodeSetUserData(m.mem, impl_.get());
  m.A = SUNDenseMatrix(kStateCount, kStateCount, m.ctx);
  m.LS = SUNLinSol_Dense(m.y, m.A, m.ctx);
  if (!m.A || !m.LS || !use_fixed_dense_solver(m.LS) || CVodeSetLinearSolver(m.mem, m.LS, m.A) != CV_SUCCESS)
    throw std::runtime_error("CVODE dense linear solver setup failed");
  CVodeSetJacFn(m.mem, Impl::jac);
  CVodeSetMaxOrd(m.mem, kMaxOrder);
  for (int k = 0; k < kStateCount; ++k) m.at_scale[k] = 1e3 * at[k];  // DQ increment floor
  CVodeSetMaxNumSteps(m.mem, 20000);
  CVodeSetInitStep(m.mem, 1e-5);
}

Stepper::~Stepper() = default;

void Stepper::set_run_ahead(double max_step_s) noexcept {
  run_ahead_s_ = max_step_s > 0.0 ? max_step_s : 0.0;
  CVodeSetMaxStep(impl_->mem, run_ahead_s_);  // 0: no limit (CVODE's default)
}

// [control thread]
void Stepper::set_state(const StateVec& x) noexcept {
  x_ = x;
  force_reinit_ = true;
}

// [control thread] Classical RK4 with equal steps of at most rk4_h_s_ over
// [t_, t1]; the input is held, as for CVODE. Fails on a non-finite state
// (the explicit method is unstable when the step is too long for the
// stiff shaft mode, see the header comment).
bool Stepper::advance_rk4(double t1, const ModelInput& u) noexcept {
  auto& m = *impl_;
  const double span = t1 - t_;
  const auto n = static_cast<long>(std::ceil(span / rk4_h_s_ * (1.0 - 1e-12)));
  const double h = span / static_cast<double>(n < 1 ? 1 : n);
  double k1[kStateCount], k2[kStateCount], k3[kStateCount], k4[kStateCount], xt[kStateCount];
  double* x = x_.data();
  double t = t_;
  for (long i = 0; i < (n < 1 ? 1 : n); ++i) {
    derivative(t, x, u, *m.p, k1);
    for (int j = 0; j < kStateCount; ++j) xt[j] = x[j] + 0.5 * h * k1[j];
    derivative(t + 0.5 * h, xt, u, *m.p, k2);
    for (int j = 0; j < kStateCount; ++j) xt[j] = x[j] + 0.5 * h * k2[j];
    derivative(t + 0.5 * h, xt, u, *m.p, k3);
    for (int j = 0; j < kStateCount; ++j) xt[j] = x[j] + h * k3[j];
    derivative(t + h, xt, u, *m.p, k4);
    for (int j = 0; j < kStateCount; ++j) x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    t = t_ + static_cast<double>(i + 1) * h;
    m.acc.rhs_evals += 4;
    ++m.acc.steps;
  }
  t_ = t1;
  for (int j = 0; j < kStateCount; ++j) {
    if (!std::isfinite(x[j])) {
      ++m.acc.failures;
      return false;
    }
  }
  return true;
}

// [control thread]
bool Stepper::advance(double t1, const ModelInput& u, bool discontinuity) noexcept {
  auto& m = *impl_;
  if (rk4_h_s_ > 0.0) {
    m.u = &u;
    ++m.acc.periods;
    force_reinit_ = false;
    return !(t1 > t_) || advance_rk4(t1, u);
  }
  m.u = &u;
  ++m.acc.periods;
  if (!(t1 > t_)) return true;
  double* yp = N_VGetArrayPointer(m.y);
  auto reinit = [&]() {
    m.harvest();
    for (int k = 0; k < kStateCount; ++k) yp[k] = x_[k];
    CVodeReInit(m.mem, t_, m.y);
    ++m.acc.reinits;
  };
  if (discontinuity || force_reinit_) reinit();
  force_reinit_ = false;
  if (!(run_ahead_s_ > 0.0)) CVodeSetStopTime(m.mem, t1);
  double tret = t_;
  int flag = CVode(m.mem, t1, m.y, &tret, CV_NORMAL);
  if (flag < 0) {
    ++m.acc.failures;
    reinit();
    CVodeSetStopTime(m.mem, t1);
    flag = CVode(m.mem, t1, m.y, &tret, CV_NORMAL);
    if (flag < 0) {
      ++m.acc.failures;
      return false;
    }
  }
  for (int k = 0; k < kStateCount; ++k) x_[k] = yp[k];
  t_ = t1;
  return true;
}

// [control thread]
double Stepper::integrator_time_s() const noexcept {
  if (rk4_h_s_ > 0.0) return t_;
  double tcur = t_;
  if (CVodeGetCurrentTime(impl_->mem, &tcur) != CV_SUCCESS) return t_;
  return tcur;
}

StepperStats Stepper::stats() const noexcept {
  auto& m = *impl_;
  StepperStats s = m.acc;
  long nf = 0, nfl = 0, ns = 0;
  CVodeGetNumRhsEvals(m.mem, &nf);
  CVodeGetNumLinRhsEvals(m.mem, &nfl);
  CVodeGetNumSteps(m.mem, &ns);
  s.rhs_evals += static_cast<std::uint64_t>(nf + nfl) + m.jac_rhs;
  s.steps += static_cast<std::uint64_t>(ns);
  return s;
}

}  // namespace gpt::plant
