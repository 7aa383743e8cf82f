// gpt/plant/stepper.hpp — CVODE (BDF, dense direct linear solver) advancing
// the model of gpt/plant/model.hpp from one control-period boundary to the
// next. Either a stop time is set before every period (SUNDIALS 6.4.1
// clears it once reached, NOTES), or, with set_run_ahead(), CVODE steps
// across boundaries with a bounded step and the state at each boundary is
// its interpolant; the integrator is re-initialised only when the caller
// reports a discontinuity (input jump, mode change, fault, attach/detach).
//
// Why BDF + dense: the regularised Coulomb friction (ω_ε = 0.01 rad/s) makes
// the shaft equation stiff whenever the spool stands still (∂ω̇/∂ω up to
// ~1e6 s⁻¹), while the cable–pelvis modes are slow; an implicit multistep
// method takes large steps through both. The state has 5 entries, so a dense
// difference-quotient Jacobian is cheapest.
//
// Inputs: ModelInput (held over the period). Outputs: the state at the period
// end. Counters: RHS evaluations (including those for the Jacobian), steps,
// re-initialisations, failures. No allocation after construction.
#pragma once

#include <cstdint>
#include <memory>

#include "gpt/plant/model.hpp"

namespace gpt::plant {

struct StepperStats {
  std::uint64_t rhs_evals = 0;   ///< f evaluations (integration + Jacobian difference quotients)
  std::uint64_t steps = 0;       ///< internal CVODE steps
  std::uint64_t reinits = 0;     ///< CVodeReInit calls (discontinuities)
  std::uint64_t periods = 0;     ///< advance() calls
  std::uint64_t failures = 0;    ///< CVode returned < 0 (recovered by re-init and retry)
};

class Stepper {
 public:
  /// Throws std::runtime_error if SUNDIALS cannot be set up.
  Stepper(const ModelParams& p, double t0_s, const StateVec& x0, double rtol = 1e-6);
  ~Stepper();
  Stepper(const Stepper&) = delete;
  Stepper& operator=(const Stepper&) = delete;

  /// [control thread] Integrate to t1_s with input u held. `discontinuity`:
  /// the input or state was changed discontinuously at the current time.
  /// Returns false if the integrator failed even after a re-init.
  bool advance(double t1_s, const ModelInput& u, bool discontinuity) noexcept;
  /// Let CVODE step across period boundaries, with internal steps of at most
  /// max_step_s (0: a stop time at every boundary, each period one step at
  /// least). The state at t1 is then CVODE's interpolant; an input change
  /// the caller does not report as a discontinuity takes effect at CVODE's
  /// next internal step, i.e. up to max_step_s − (t1 − t0) late. Reported
  /// discontinuities re-initialise at the period start as before. May be
  /// changed between periods (no allocation).
  void set_run_ahead(double max_step_s) noexcept;
  /// Reference stepping for benchmarks (docs/performance.md, figure 2):
  /// h_s > 0 replaces CVODE by the classical fixed-step 4th-order
  /// Runge–Kutta method with at most h_s per step (each period is split into
  /// equal steps); 0 goes back to CVODE. Setup time only.
  void set_fixed_step_rk4(double h_s) noexcept {
    rk4_h_s_ = h_s > 0.0 ? h_s : 0.0;
    force_reinit_ = true;  // CVODE restarts from the current state if chosen again
  }
  /// [control thread] Overwrite the state (a discontinuity; next advance re-inits).
  void set_state(const StateVec& x) noexcept;

  /// [control thread] CVODE's own time: how far its last internal step
  /// reached (≥ time_s() when it ran ahead of the boundary).
  double integrator_time_s() const noexcept;

  const StateVec& state() const noexcept { return x_; }
  double time_s() const noexcept { return t_; }
  StepperStats stats() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  StateVec x_{};
  double t_ = 0.0;
  bool force_reinit_ = false;
  double rk4_h_s_ = 0.0;
  double run_ahead_s_ = 0.0;
  bool advance_rk4(double t1_s, const ModelInput& u) noexcept;
};

}  // namespace gpt::plant
