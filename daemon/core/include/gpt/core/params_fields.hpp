// gpt/core/params_fields.hpp — the field list of Params: every tunable
// number of the core with its key, unit, bound and seed source, written once.
//
// visit_params(p, v) calls, in order, for every field of p (Params or const
// Params):
//   v.section(key, body)                       nested mapping; body() visits its fields
//   v.real(key, double&, Bound, unit, source)
//   v.integer(key, int&, Bound, unit, source)
//   v.flag(key, bool&, source)
//   v.choice(key, Enum&, names, source)         names[i] is the spelling of Enum(i)
// The config loader reads YAML through it, to_yaml() writes through it, the
// core's Params check and `gptd --print-params` walk it. The device profile
// (`profile`) is not in the list: it selects the defaults the list starts from.
// check_params_consistency() holds the rules that join two fields.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "gpt/core/brake_controller.hpp"
#include "gpt/core/operator_params.hpp"
#include "gpt/core/params.hpp"

namespace gpt::core {

inline constexpr std::array<const char*, 2> kProfileNames{"gpt", "force_display"};
inline constexpr std::array<const char*, 2> kBrakeModelNames{"gpt_power", "force_display_hysteresis"};
inline constexpr std::array<const char*, 3> kActuatorsNames{"both", "brake_only", "motor_only"};
inline constexpr std::array<const char*, 3> kTensionSourceNames{"auto", "load_cell", "estimate"};

namespace bounds {
inline constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Bound closed(double lo, double hi) { return Bound{lo, hi, false, false}; }
constexpr Bound above_upto(double lo, double hi) { return Bound{lo, hi, true, false}; }
constexpr Bound at_least(double lo) { return Bound{lo, kInf, false, false}; }
}  // namespace bounds

/// Keeps the dotted key path ("brake.ramp_time_s") for visitors that need it:
/// derive from it and use key(k). Setup time only (allocates).
struct KeyPath {
  std::string prefix;
  template <class Body>
  void section(const char* k, const Body& body) {
    const std::string saved = prefix;
    prefix += std::string(k) + ".";
    body();
    prefix = saved;
  }
  std::string key(const char* k) const { return prefix + k; }
};

// Upper bounds of the PD and adaptation gains of eqs. 2.3.4 and 2.3.5, so
// that no finite configuration overflows the laws: K_p ≤ 1e6 1/s² keeps the
// natural frequency √K_p ≤ 1000 rad/s, below the 1 kHz loop's Nyquist
// frequency (π·1000 rad/s); K_d ≤ 2000 1/s keeps K_d·T ≤ 2 at 1 kHz, where
// an explicit rate term stops being stable; γ ≤ 1 is 1e8 times the
// default adaptation gains.
inline constexpr Bound kPdStiffnessBound{0, 1e6, false, false};
inline constexpr Bound kPdDampingBound{0, 2000, false, false};
inline constexpr Bound kAdaptationGainBound{0, 1, false, false};

template <class P, class V>
void visit_power_model(P& m, V& v, const char* source) {
  using namespace bounds;
  v.real("c0_A", m.c0_A, closed(-10, 10), "A", source);
  v.real("c1_A", m.c1_A, closed(-100, 100), "A/(N·m)^(1/2)", source);
  v.real("c2_A", m.c2_A, closed(-100, 100), "A/(N·m)^(1/3)", source);
  v.real("c3_A", m.c3_A, closed(-100, 100), "A/(N·m)^(1/4)", source);
}

template <class P, class V>
void visit_params(P& p, V& v) {
  using namespace bounds;
  v.real("control_rate_Hz", p.control_rate_Hz, closed(10, 10000), "Hz", "DESIGN §3 (1 kHz)");
  v.section("spool", [&] {
    v.real("radius_m", p.spool.radius_m, above_upto(0.001, 0.2), "m", "§3.3.2 (GPT), §2.2.1 (force display)");
    v.integer("encoder_counts_per_rev", p.spool.encoder_counts_per_rev, closed(4, 1 << 24), "counts", "§2.2.1");
  });
  v.section("brake", [&] {
    v.choice("model", p.brake.model, kBrakeModelNames, "eq. 3.3.2 / eqs. 2.3.1, 2.3.2");
    v.section("gpt", [&] { visit_power_model(p.brake.gpt, v, "eq. 3.3.2"); });
    v.section("rising", [&] { visit_power_model(p.brake.rising, v, "eq. 2.3.1"); });
    v.section("falling", [&] { visit_power_model(p.brake.falling, v, "eq. 2.3.2"); });
    v.real("max_torque_Nm", p.brake.max_torque_Nm, above_upto(0, 100), "N·m", "§3.3.2, §2.2.1");
    v.real("max_current_A", p.brake.max_current_A, above_upto(0, 10), "A", "eq. 3.3.2 at 6.78 N·m gives 0.32 A");
    v.real("ramp_time_s", p.brake.ramp_time_s, kRampTimeBound, "s", "§3.3.3, Fig. 3.4");
    v.real("lock_torque_Nm", p.brake.lock_torque_Nm, above_upto(0, 100), "N·m", "§3.3.4 Motor Error");
    v.real("rate_limit_A_s", p.brake.rate_limit_A_s, above_upto(0, 1e6), "A/s", "safety stage (not in the seed)");
    v.flag("compensate_walking_angle", p.brake.compensate_walking_angle, "§3.7");
    v.real("release_time_s", p.brake.release_time_s, closed(0, 2), "s", "DESIGN §9.8 (0 = the seed's Stop)");
    v.real("dead_zone_current_A", p.brake.dead_zone_current_A, closed(0, 1), "A", "eq. 3.3.2 at τ_0 = 0.11 N·m (§3.3.2)");
  });
  v.section("motor", [&] {
    v.real("kt_Nm_A", p.motor.kt_Nm_A, above_upto(0, 10), "N·m/A", "eq. 3.3.1");
    v.real("max_current_A", p.motor.max_current_A, above_upto(0, 50), "A", "§2.5.1");
    v.real("continuous_torque_Nm", p.motor.continuous_torque_Nm, above_upto(0, 10), "N·m", "Table 2.1, §2.5.1");
    v.real("friction_comp_Nm", p.motor.friction_comp_Nm, kFrictionCompBound, "N·m", "§3.3.3");
    v.real("reel_tau0_Nm", p.motor.reel_tau0_Nm, kReelTau0Bound, "N·m", "eq. 3.3.1");
    v.real("reel_gain_Nms", p.motor.reel_gain_Nms, closed(0, 1), "N·m·s", "eq. 3.3.1");
    v.real("reel_speed_rad_s", p.motor.reel_speed_rad_s, kReelSpeedBound, "rad/s", "eq. 3.3.1");
    v.real("rate_limit_A_s", p.motor.rate_limit_A_s, above_upto(0, 1e6), "A/s", "safety stage (not in the seed)");
  });
  v.section("gait", [&] {
    v.real("link_timeout_s", p.gait.link_timeout_s, closed(0.005, 5), "s", "§3.3.1 (100 Hz frames)");
    v.flag("check_plausibility", p.gait.check_plausibility, "DESIGN §9.9 (false = Fig. 3.6 caption)");
    v.integer("plausible_strides", p.gait.plausible_strides, closed(1, 20), "strides", "DESIGN §9.9");
    v.integer("dead_switch_strides", p.gait.dead_switch_strides, closed(0, 20), "strides",
              "DESIGN §9.9 (0 = off; a switch that worked, then unchanged for this many strides)");
  });
  v.section("supervisor", [&] {
    auto& s = p.supervisor;
    v.real("resisting_timer_s", s.resisting_timer_s, closed(0, 1), "s", "Fig. 3.6 (delay not printed)");
    v.real("motor_error_speed_rad_s", s.motor_error_speed_rad_s, above_upto(0, 100), "rad/s", "§3.3.4");
    v.real("motor_error_window_s", s.motor_error_window_s, closed(0, 1), "s", "§3.3.4");
    v.real("reel_overspeed_rad_s", s.reel_overspeed_rad_s, above_upto(0, 1000), "rad/s", "§3.3.4");
    v.real("reel_coast_s", s.reel_coast_s, closed(0, 5), "s", "§3.3.4");
    v.real("reel_done_angle_rad", s.reel_done_angle_rad, closed(0, 100), "rad", "§3.3.4");
    v.real("reel_timeout_s", s.reel_timeout_s, above_upto(0, 3600), "s", "§3.3.4");
    v.real("max_force_N", s.max_force_N, above_upto(0, 1000), "N", "DESIGN §9.3");
    v.real("max_tick_gap_s", s.max_tick_gap_s, closed(0.002, 1), "s", "DESIGN §9.6");
    v.integer("gentle_start_steps", s.gentle_start_steps, closed(1, 50), "steps", "DESIGN §9.8 (1 = §3.3.4)");
    v.real("stance_bound_factor", s.stance_bound_factor, closed(1, 10), "—", "DESIGN §9.7");
    v.real("single_stance_cap_s", s.single_stance_cap_s, above_upto(0, 3600), "s", "DESIGN §9.7");
    v.real("double_support_min_s", s.double_support_min_s, closed(0, 3600), "s", "DESIGN §9.7");
    v.real("double_support_cap_s", s.double_support_cap_s, above_upto(0, 3600), "s", "DESIGN §9.7");
    v.flag("tether_check", s.tether_check, "DESIGN §9.10 (false = the seed's reel, §3.3.4)");
    v.real("tether_tension_N", s.tether_tension_N, above_upto(0, 100), "N", "DESIGN §9.10");
    v.real("tether_speed_rad_s", s.tether_speed_rad_s, above_upto(0, 100), "rad/s", "DESIGN §9.10");
    v.real("reel_max_tension_N", s.reel_max_tension_N, above_upto(0, 100), "N", "DESIGN §9.10 (eq. 3.3.1)");
    v.real("tether_window_s", s.tether_window_s, closed(0, 1), "s", "DESIGN §9.10");
    v.real("reel_stall_speed_rad_s", s.reel_stall_speed_rad_s, closed(0, 100), "rad/s", "DESIGN §9.10 (v_des, eq. 3.3.1)");
    v.real("reel_stall_s", s.reel_stall_s, above_upto(0, 60), "s", "DESIGN §9.10");
    v.real("load_cell_timeout_s", s.load_cell_timeout_s, closed(0.005, 5), "s", "§2.2.2 (62.5 Hz)");
    v.real("free_pull_N", s.free_pull_N, closed(0, 500), "N",
           "docs/safety.md (0 = off, the seed; drag at 0 % BL, Table 3.3)");
    v.real("free_pull_window_s", s.free_pull_window_s, closed(0.005, 5), "s", "docs/safety.md");
    v.real("free_pull_settle_s", s.free_pull_settle_s, closed(0, 5), "s", "docs/safety.md (field decay, §3.3.3)");
    v.real("recoil_drop_N", s.recoil_drop_N, closed(0, 500), "N",
           "docs/safety.md (0 = off, the seed; load-cell noise 0.3 N, §2.2.2)");
    v.real("recoil_speed_rad_s", s.recoil_speed_rad_s, above_upto(0, 20), "rad/s",
           "docs/safety.md (walking pays out ≈ v/r = 16 rad/s at 0.2 m/s, r = 1.27 cm)");
    v.real("recoil_still_rise_N", s.recoil_still_rise_N, closed(0, 500), "N",
           "docs/safety.md (0 = off; the cable ≈ 1.5 kN/m × the pelvis's speed)");
    v.real("recoil_still_speed_rad_s", s.recoil_still_speed_rad_s, above_upto(0, 100), "rad/s",
           "docs/safety.md (4 rad/s × r = 6 cm/s of cable paid out)");
    v.real("recoil_still_s", s.recoil_still_s, closed(0.005, 1), "s", "docs/safety.md (load cell 62.5 Hz, §2.2.2)");
    v.real("recoil_still_min_N", s.recoil_still_min_N, closed(0, 500), "N", "docs/safety.md");
    v.real("recoil_release_time_s", s.recoil_release_time_s, closed(-1, 1), "s",
           "docs/safety.md (< 0: brake.release_time_s)");
  });
  v.section("force_display", [&] {
    auto& f = p.force_display;
    v.choice("actuators", f.actuators, kActuatorsNames, "Fig. 2.3c, §2.5.1");
    v.real("reel_threshold_rad", f.reel_threshold_rad, closed(0, 100), "rad", "eq. 2.4.1");
    v.real("free_space_comp_Nm", f.free_space_comp_Nm, closed(0, 0.15), "N·m", "§2.5.1");
    v.real("sonar_timeout_s", f.sonar_timeout_s, closed(0.01, 5), "s", "§2.2.2 (25 Hz)");
    v.real("damper_filter_s", f.damper_filter_s, closed(0, 2), "s", "§2.5.2 (ours: the damper's speed low-pass)");
    v.real("reel_kp_1_s2", f.reel_kp_1_s2, kPdStiffnessBound, "1/s²", "eq. 2.3.4");
    v.real("reel_kd_1_s", f.reel_kd_1_s, kPdDampingBound, "1/s", "eq. 2.3.4");
    v.real("inertia_kgm2", f.inertia_kgm2, above_upto(0, 1), "kg·m²", "Table 2.1");
    v.real("damping_Nms", f.damping_Nms, closed(0, 1), "N·m·s", "Table 2.1");
    v.real("friction_Nm", f.friction_Nm, closed(0, 1), "N·m", "Table 2.1");
  });
  v.section("force_loop", [&] {
    auto& f = p.force_loop;
    v.flag("enabled", f.enabled, "ours: force on target (false = eq. 3.3.2 open loop, §3.3.3)");
    v.choice("source", f.source, kTensionSourceNames, "§2.2.2 load cell / shaft model");
    v.real("adapt_rate", f.adapt_rate, closed(0, 1), "—", "ours: per-step correction of eq. 3.3.2");
    v.real("correction_initial", f.correction_initial, closed(0.1, 10), "—", "ours (1 = eq. 3.3.2)");
    v.real("correction_min", f.correction_min, closed(0.1, 10), "—", "ours");
    v.real("correction_max", f.correction_max, closed(0.1, 10), "—", "ours");
    v.real("plateau_ratio", f.plateau_ratio, closed(0.8, 1.2), "—", "ours (Table 3.3 segment mean, Fig. 3.9)");
    v.flag("learn_aim", f.learn_aim, "ours: learn the plateau aim from each step's Table 3.3 segment mean (load cell)");
    v.real("aim_rate", f.aim_rate, closed(0, 1), "—", "ours: share of a segment's log error corrected per step");
    v.real("segment_level_N", f.segment_level_N, above_upto(0, 100), "N", "ours (Table 3.3 residual 4.5 N, Fig. 3.9)");
    v.real("aim_min", f.aim_min, closed(0.5, 2), "—", "ours");
    v.real("aim_max", f.aim_max, closed(0.5, 2), "—", "ours");
    v.real("settle_s", f.settle_s, closed(0, 1), "s", "ours (Table 3.2 onset 51 ms)");
    v.real("brake_lag_s", f.brake_lag_s, closed(0, 1), "s", "ours (Table 3.2 onset 51 ms)");
    v.real("shaped_lag_s", f.shaped_lag_s, above_upto(0, 1), "s", "ours");
    v.real("boost_max", f.boost_max, closed(1, 5), "—", "ours");
    v.real("trim_gain_Nm_N", f.trim_gain_Nm_N, closed(0, 0.2), "N·m/N", "ours (r = 0.0159 m cancels all)");
    v.real("trim_max_Nm", f.trim_max_Nm, closed(0, 10), "N·m", "ours (Table 2.1: 0.35 N·m continuous)");
    v.real("trim_filter_s", f.trim_filter_s, closed(0, 1), "s", "ours (§2.2.2 load cell 62.5 Hz)");
    v.real("active_damping_Nms", f.active_damping_Nms, closed(0, 1), "N·m·s", "ours");
    v.real("inertia_kgm2", f.inertia_kgm2, closed(0, 1), "kg·m²", "Table 2.1");
    v.real("motor_friction_Nm", f.motor_friction_Nm, closed(0, 1), "N·m", "§2.2.1, Table 2.1");
    v.real("damping_Nms", f.damping_Nms, closed(0, 1), "N·m·s", "Table 2.1");
  });
  v.section("release_boost", [&] {
    auto& r = p.release_boost;
    v.real("torque_Nm", r.torque_Nm, closed(0, 10), "N·m", "ours: forward unwinding at release (0 = the seed)");
    v.real("reference_force_N", r.reference_force_N, closed(0, 1000), "N",
           "ours: the boost is torque_Nm from this set force on, in proportion below it (0 = at every force)");
    v.real("time_s", r.time_s, closed(0, 0.2), "s", "ours (Table 3.2 termination 113 ms)");
    v.real("end_tension_N", r.end_tension_N, closed(0, 100), "N", "ours (Table 3.3 residual 4.5 N)");
    v.real("overspeed_rad_s", r.overspeed_rad_s, above_upto(0, 1000), "rad/s", "ours");
  });
  v.section("drag_comp", [&] {
    auto& c = p.drag_comp;
    v.real("torque_Nm", c.torque_Nm, closed(0, 1), "N·m", "ours: beyond §3.3.3 (0 = the seed)");
    v.real("full_speed_rad_s", c.full_speed_rad_s, above_upto(0, 1000), "rad/s", "ours");
    v.real("friction_Nm", c.friction_Nm, above_upto(0, 1), "N·m", "§3.3.2 τ_0 + Table 2.1 motor friction");
    v.real("min_tension_N", c.min_tension_N, closed(0, 100), "N", "ours");
    v.real("damping_Nms", c.damping_Nms, closed(0, 1), "N·m·s", "ours");
    v.real("speed_filter_s", c.speed_filter_s, above_upto(0, 1), "s", "ours");
  });
  v.section("predict", [&] {
    auto& q = p.predict;
    v.flag("enabled", q.enabled, "ours: predictive gait timing (false = Fig. 3.6's reactive switching, §3.3.4)");
    v.integer("history_strides", q.history_strides, closed(1, 8), "strides", "ours: interval averaging");
    v.integer("min_strides", q.min_strides, closed(1, 8), "strides", "ours");
    v.real("max_sd_s", q.max_sd_s, above_upto(0, 1), "s", "ours");
    v.real("lead_on_s", q.lead_on_s, closed(0, 0.1), "s", "ours: measured onset lags (Table 3.2 onset 51 ms)");
    v.real("lead_off_s", q.lead_off_s, closed(0, 0.1), "s", "ours: measured release lags (Table 3.2 termination 113 ms)");
    v.real("release_level_N", q.release_level_N, above_upto(0, 100), "N", "ours (Table 3.3 residual 4.5 N)");
    v.real("decay_allowance_s", q.decay_allowance_s, closed(0, 0.5), "s", "ours: field decay lead_off_s covers");
    v.real("max_extra_lead_s", q.max_extra_lead_s, closed(0, 0.1), "s", "ours: learned lead beyond lead_off_s (0 = fixed lead)");
    v.real("cancel_tol_s", q.cancel_tol_s, closed(0, 0.1), "s", "ours");
    v.real("max_interval_s", q.max_interval_s, above_upto(0, 5), "s", "ours");
    v.real("max_frame_age_s", q.max_frame_age_s, above_upto(0, 1), "s", "ours (§2.2.2: 100 Hz radio frames)");
  });
  v.section("ident", [&] {
    auto& i = p.ident;
    v.real("amplitude_rad", i.amplitude_rad, above_upto(0, 1000), "rad", "eq. 2.3.6");
    v.real("kp_1_s2", i.kp_1_s2, kPdStiffnessBound, "1/s²", "eq. 2.3.4");
    v.real("kd_1_s", i.kd_1_s, kPdDampingBound, "1/s", "eq. 2.3.4");
    v.real("friction_Nm", i.friction_Nm, closed(0, 1), "N·m", "§2.3.2");
    v.real("gamma_J", i.gamma_J, kAdaptationGainBound, "—", "eq. 2.3.5");
    v.real("gamma_b", i.gamma_b, kAdaptationGainBound, "—", "eq. 2.3.5");
    v.real("J0_kgm2", i.J0_kgm2, above_upto(0, 1), "kg·m²", "eq. 2.3.5");
    v.real("b0_Nms", i.b0_Nms, closed(0, 1), "N·m·s", "eq. 2.3.5");
  });
  v.section("calibration", [&] {
    auto& c = p.calibration;
    v.flag("enabled", c.enabled, "§2.3.1 (Start runs the current schedule instead of a trial)");
    v.real("start_current_A", c.start_current_A, above_upto(0, 10), "A", "§2.3.1, Fig. 3.3");
    v.real("max_current_A", c.max_current_A, above_upto(0, 10), "A", "§2.3.1, Fig. 3.3");
    v.integer("steps", c.steps, closed(2, 100), "levels", "§2.3.1 (rising; falling has one fewer)");
    v.real("dwell_s", c.dwell_s, closed(0.5, 60), "s", "§2.3.1 (mean while the shaft turns)");
  });
}

/// Rules joining two fields. report(section, key, message) once per broken rule.
template <class Report>
void check_params_consistency(const Params& p, Report&& report) {
  if (p.brake.lock_torque_Nm > p.brake.max_torque_Nm)
    report("brake", "lock_torque_Nm", "must not exceed brake.max_torque_Nm");
  if (p.supervisor.reel_overspeed_rad_s <= p.motor.reel_speed_rad_s)
    report("supervisor", "reel_overspeed_rad_s", "must exceed motor.reel_speed_rad_s, or every reel would be a runaway");
  if (p.spool.radius_m > 0 && p.supervisor.max_force_N * p.spool.radius_m > p.brake.max_torque_Nm + 1e-12)
    report("supervisor", "max_force_N", "max_force_N x spool.radius_m exceeds brake.max_torque_Nm");
  if (p.supervisor.double_support_min_s > p.supervisor.double_support_cap_s)
    report("supervisor", "double_support_min_s", "must not exceed supervisor.double_support_cap_s");
  if (p.profile != DeviceProfile::kForceDisplay && p.force_display.actuators != Actuators::kBoth)
    report("force_display", "actuators", "brake_only and motor_only apply only to profile force_display (Fig. 2.3c)");
  if (p.brake.dead_zone_current_A >= p.brake.max_current_A)
    report("brake", "dead_zone_current_A", "must be below brake.max_current_A");
  if (p.supervisor.reel_stall_speed_rad_s >= p.motor.reel_speed_rad_s)
    report("supervisor", "reel_stall_speed_rad_s", "must be below motor.reel_speed_rad_s, or every reel would stall");
  if (p.calibration.start_current_A >= p.calibration.max_current_A)
    report("calibration", "start_current_A", "must be below calibration.max_current_A");
  if (p.calibration.max_current_A > p.brake.max_current_A)
    report("calibration", "max_current_A", "must not exceed brake.max_current_A");
  if (p.calibration.enabled && p.profile != DeviceProfile::kGpt)
    report("calibration", "enabled", "the calibration run applies only to profile gpt (§3.3.2)");
  // DESIGN §9.3 for the open-loop run: by the brake's own model (eq. 3.3.2)
  // the top level must not ask more than supervisor.max_force_N.
  if (p.profile == DeviceProfile::kGpt && p.brake.model == BrakeModel::kGptPower &&
      p.calibration.max_current_A > power_model_current_A(p.brake.gpt, p.supervisor.max_force_N * p.spool.radius_m))
    report("calibration", "max_current_A",
           "above the current brake.gpt (eq. 3.3.2) gives for supervisor.max_force_N x spool.radius_m");
  const ForceLoopParams& fl = p.force_loop;
  if (fl.correction_min > fl.correction_max)
    report("force_loop", "correction_min", "must not exceed force_loop.correction_max");
  if (fl.correction_initial < fl.correction_min || fl.correction_initial > fl.correction_max)
    report("force_loop", "correction_initial", "must lie in [force_loop.correction_min, force_loop.correction_max]");
  if (fl.aim_min > fl.aim_max) report("force_loop", "aim_min", "must not exceed force_loop.aim_max");
  if (fl.shaped_lag_s > fl.brake_lag_s && fl.brake_lag_s > 0.0)
    report("force_loop", "shaped_lag_s", "must not exceed force_loop.brake_lag_s (the shaping only leads)");
  if (fl.trim_max_Nm > p.motor.continuous_torque_Nm)
    report("force_loop", "trim_max_Nm", "must not exceed motor.continuous_torque_Nm");
  if (p.release_boost.torque_Nm > p.motor.continuous_torque_Nm)
    report("release_boost", "torque_Nm", "must not exceed motor.continuous_torque_Nm");
  if (p.drag_comp.torque_Nm > 0.0 && p.drag_comp.torque_Nm >= p.drag_comp.friction_Nm)
    report("drag_comp", "torque_Nm", "must be below drag_comp.friction_Nm, or the spool would unwind by itself (slack cable)");
  if (p.drag_comp.torque_Nm > 0.0 && p.drag_comp.torque_Nm < p.motor.friction_comp_Nm)
    report("drag_comp", "torque_Nm", "must be 0 (off) or at least motor.friction_comp_Nm");
  if (p.predict.min_strides > p.predict.history_strides)
    report("predict", "min_strides", "must not exceed predict.history_strides");
  if (p.supervisor.max_tick_gap_s * p.control_rate_Hz < 2.0)
    report("supervisor", "max_tick_gap_s", "must be at least two control periods (1 / control_rate_Hz)");
}

}  // namespace gpt::core
