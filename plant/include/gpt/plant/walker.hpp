// gpt/plant/walker.hpp — the simulated person: a gait clock, per-leg
// anterior–posterior ground reaction forces on a point-mass pelvis (braking
// bounded by speed, a stance-phase response to the cable load the leg works
// against), a stride-to-stride speed regulator, optional hemiparesis, and
// the trial structure (stand, walk away, stop at the end of the walkway or
// when told, detach, walk back), with a balance step after a sudden
// release. For the force display (§2.5) a hand-held user moving away and
// back. docs/plant.md §Walker.
//
// Inputs: trial events (Start, Stop), the pelvis state at each control-period
// boundary, the cable impulse of each period. Outputs: the external force on
// the pelvis F(t, x, v) for the model (a pure function between period
// boundaries), true foot contacts and stance intervals, attach/detach.
// State: the mode, the planned steps, the felt cable tension, the RNG.
// Deterministic given the seed. Legs: 0 = resisted, 1 = unresisted.
#pragma once

#include <cstdint>
#include <random>

#include "gpt/plant/scenario.hpp"

namespace gpt::plant {

/// Deterministic RNG: std::mt19937_64 (bit-exact by the standard) with
/// hand-written uniform/normal transforms (byte-identical across libraries).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : eng_(seed) {}
  double uniform() noexcept { return static_cast<double>(eng_() >> 11) * 0x1.0p-53; }  ///< [0, 1)
  double normal() noexcept;                                                              ///< N(0, 1), Box–Muller
 private:
  std::mt19937_64 eng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

enum class WalkerMode : std::uint8_t {
  kStandAttached = 0,  ///< at start_x, harness on, waiting for Start
  kWaiting = 1,        ///< Start seen, reaction time running
  kWalking = 2,        ///< walking away
  kStopping = 3,       ///< last steps planned, coming to a stop
  kHold = 4,           ///< standing at the end, harness still on
  kReturning = 5,      ///< harness off, walking back
  kStandDetached = 6,  ///< back at start_x, harness off (re-attached at the next Start)
  kHandMoving = 7,     ///< force display: hand moving away/back
};
const char* to_string(WalkerMode m) noexcept;

struct Step {
  double on_s = -1.0;     ///< heel strike (contact begins)
  double off_s = -1.0;    ///< toe off (contact ends); 1e9 = stays down
  double g_on_s = 0.0;    ///< GRF profile window [g_on, g_off]
  double g_off_s = 0.0;
  double brake_N = 0.0;   ///< peak braking (first half of the window)
  double prop_N = 0.0;    ///< peak propulsion (second half)
  bool load_response = false;  ///< the leg answers the cable load it works against (not in stopping steps)
};

class Walker {
 public:
  Walker(const Scenario& s, std::uint64_t seed);

  /// [control thread] Start pressed.
  void on_start(double t_s) noexcept;
  /// [control thread] Stop pressed: a walking person comes to a halt in the
  /// next two steps (stopping steps planned from the next heel strike).
  void on_stop(double t_s) noexcept;

  /// [control thread] Before integrating [t0, t1]: plan steps, change modes.
  /// Returns true when the external force law changes discontinuously
  /// (the integrator must re-initialise at t0).
  bool begin_period(double t0_s, double t1_s, double x_m, double v_m_s) noexcept;
  /// [control thread] After integrating: the period's cable impulse on the pelvis [N·s].
  void end_period(double t1_s, double x_m, double v_m_s, double cable_impulse_Ns) noexcept;

  /// [control thread] External (ground/hand) force on the pelvis at t, + away.
  double force_N(double t_s, double x_m, double v_m_s) const noexcept;
  /// [control thread] GRF of one leg at t with pelvis speed v (+ propulsion); 0 when not walking.
  double grf_N(int leg, double t_s, double v_m_s) const noexcept;
  bool contact(int leg, double t_s) const noexcept;
  const Step& last_step(int leg) const noexcept { return steps_[leg]; }
  /// The cable tension the person feels (low-passed, docs/plant.md §Walker) [N].
  double felt_tension_N() const noexcept { return felt_N_; }
  /// Steps to regain balance taken so far (after a sudden release).
  int balance_steps() const noexcept { return balance_steps_; }
  /// Push-off impulse per resisted-leg step carried over from earlier trials [N·s] (0 unless adaptation_rate > 0).
  double adaptation_Ns() const noexcept { return adapt_Ns_; }

  WalkerMode mode() const noexcept { return mode_; }
  bool attached() const noexcept { return attached_; }
  /// Set when the harness was (re-)attached during the last begin_period (backend re-anchors the cable).
  bool just_attached() const noexcept { return just_attached_; }
  /// After begin_period: the external force law of this period is the same
  /// function of (t, x, v) as in the previous one. False while walking or
  /// stopping (each period plans steps and updates the felt tension the
  /// load response answers) and in a period that changed the mode or began
  /// a hand move.
  bool force_law_unchanged() const noexcept { return law_unchanged_; }
  int steps_taken() const noexcept { return steps_taken_; }
  int trials_started() const noexcept { return trials_; }
  double start_x_m() const noexcept { return plan_.start_x_m; }

  static double force_thunk(const void* self, double t, double x, double v) noexcept {
    return static_cast<const Walker*>(self)->force_N(t, x, v);
  }

 private:
  void plan_step(double t_hs, double t_s, double x, double v) noexcept;
  bool begin_period_law(double t0_s, double t1_s, double x_m, double v_m_s) noexcept;
  void depart(double t0) noexcept;
  double window(int leg, double t_s) const noexcept;
  double mean_speed(double t_s, double x, double v) const noexcept;
  double predict_stop_x(double t_hs, double t0, double x, double v) const noexcept;

  SubjectParams subj_;
  WalkPlan plan_;
  Rng rng_;
  WalkerMode mode_ = WalkerMode::kStandAttached;
  bool attached_ = true;
  bool just_attached_ = false;
  bool law_unchanged_ = false;
  bool pending_start_ = false;
  double t_depart_s_ = 0.0;
  double t_mode_s_ = 0.0;
  double x_hold_m_ = 0.0;
  double stride0_s_ = 1.0;
  double prop0_N_ = 137.0;
  Step steps_[2];
  int next_leg_ = 1;
  double next_hs_s_ = 1e18;
  int stop_steps_ = 0;      ///< 0 = walking; 1, 2 = stop steps planned; 3 = closing step planned
  double stop_end_s_ = 0.0;
  double impulse_Ns_ = 0.0; ///< cable impulse since the last planned step
  double drag_N_ = 0.0;     ///< mean cable pull over the last step
  double brake0_N_ = 137.0; ///< nominal peak braking at the preferred speed (bounded by speed)
  double t_period0_s_ = 0.0;  ///< start of the current control period
  double felt_N_ = 0.0;       ///< cable tension felt through the pelvis, first-order lag
  bool stop_requested_ = false;
  double load_Ns_ = 0.0;    ///< resisted leg's load-response impulse in this walk
  int load_steps_ = 0;      ///< resisted-leg steps in this walk
  double adapt_Ns_ = 0.0;   ///< push-off impulse per resisted step carried across trials (SubjectParams::adaptation_rate)
  bool balance_pending_ = false;  ///< a sudden release was felt: the next step is a balance step
  int balance_steps_ = 0;
  int hs_count_ = 0;           ///< steps planned in this walk (up to 2 remembered)
  double hs_t_s_[2] = {0, 0};  ///< times and pelvis positions where the last two steps were planned ([0] newest)
  double hs_x_m_[2] = {0, 0};
  int steps_taken_ = 0;
  int trials_ = 0;
  double hand_t0_s_ = 0.0;
  int hand_moves_ = 0;            ///< moves begun (WalkPlan::hand_speed_step_m_s)
  double hand_speed_m_s_ = 0.0;   ///< speed of the current move
};

}  // namespace gpt::plant
