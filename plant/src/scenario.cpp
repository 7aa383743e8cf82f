// plant/src/scenario.cpp — scenario loader, canonical YAML writer, default.
//
// YAML layout (also in docs/scenarios.md). Key names are the struct field
// names of gpt/plant/scenario.hpp; every key is optional (the struct default
// applies) except where marked REQUIRED.
//
//   name: verification-40bl        # default: file name without directory/extension
//   description: "..."
//   seed: 1                        # unsigned 64-bit integer
//   end_time_s: 250                # REQUIRED, > 0
//   rig:      { kind: gpt|force_display, spool_radius_m, inertia_kgm2, damping_Nms,
//               motor_kt_Nm_A, motor_friction_Nm, motor_current_lag_s,
//               motor_max_current_A, brake_friction_Nm, brake_max_torque_Nm,
//               encoder_counts_per_rev, cable_EA_N, cable_damping_ratio,
//               cable_initial_length_m,
//               shaft: both|brake_only|motor_only (force_display only, Fig. 2.3c),
//               bearing_friction_Nm (only with brake_only or motor_only) }
//   subject:  { mass_kg, speed_m_s, cadence_steps_min, stance_fraction,
//               paretic_propulsion_share, paretic_stance_scale, paretic_is_resisted,
//               walking_angle_rad, reaction_time_s, stride_variability,
//               regulator_gain, max_propulsion_scale, load_response_gain, load_response_lag_s,
//               adaptation_rate }
//   walk:     { kind: walker|hand, start_x_m, distance_m, detach_delay_s,
//               return_speed_m_s, hand_speed_m_s, hand_travel_m, hand_pause_s,
//               hand_speed_step_m_s }
//   sensors:  { radio_rate_Hz, radio_latency_s, radio_latency_jitter_s, radio_loss_rate,
//               heel_switch_delay_s, heel_switch_delay_sd_s, toe_switch_lead_s,
//               toe_switch_lead_sd_s, encoder_rate_Hz, sonar_rate_Hz,
//               sonar_resolution_m, load_cell_rate_Hz, load_cell_noise_N }
//   faults:                        # list; sorted by t_s on load (stable)
//     - { t_s (REQUIRED), duration_s (>= 0, 0 = until the end),
//         kind (REQUIRED): radio_loss|radio_burst|switch_stuck_on|switch_dead|
//                          motor_runaway|encoder_glitch|cable_snap|serial_unplug|
//                          radio_unplug|wire_corrupt|sensor_nan|can_unplug (wire_corrupt and
//                          can_unplug act only on gpt-plant's wires),
//         value (radio_loss: loss probability [0,1]; wire_corrupt: probability a
//                byte is corrupted [0,1]; motor_runaway: A, < 0 = reel
//                direction; encoder_glitch: counts, integer, != 0),
//         mask (switch_stuck_on/switch_dead only, REQUIRED there: 12-bit switch
//               mask, frame.hpp layout, != 0; decimal, 0x.. hex or 0b.. binary) }
//   script:                        # list; MUST be sorted by t_s
//     - { t_s (REQUIRED), command (REQUIRED): start|stop|reel|manual_reel_start|
//                                             manual_reel_stop|set,
//         subject (start only, >= 0),
//         force_N | percent_bl + baseline_N (start only, exactly one form;
//                                            force_N = percent_bl * baseline_N / 100),
//         haptic (start only, force display): free_space|constant_force|spring|damper,
//         stiffness_N_m (start only, 0..1e5), damping_Ns_m (start only, 0..1e4),
//         param (set only, REQUIRED there): a name of the daemon's operator
//               table (ramp_time_s, ..., walking_angle_rad; docs/parameters.md),
//         value (set only, REQUIRED there, within that parameter's bound) }
//       names, values and the Start fields are judged by the daemon's
//       command check (ScriptCheck) when the loader is given one
//
// Consistency checks: script sorted by t_s; no script command or fault start
// beyond end_time_s; a key that does not apply to a command/fault kind is an
// error (e.g. mask on a radio_burst) rather than silently ignored.
//
// Every problem is collected (file:line:col: key.path: message) and thrown
// at once as yamlcheck::LoadError; a Scenario is returned only when there
// were none. Not for the control thread.
#include "gpt/plant/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "gpt/yamlcheck/emit.hpp"
#include "gpt/yamlcheck/reader.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

namespace gpt::plant {

namespace yc = gpt::yamlcheck;

namespace {

const std::vector<std::string> kRigKinds = {"gpt", "force_display"};
const std::vector<std::string> kShaftCouplings = {"both", "brake_only", "motor_only"};
const std::vector<std::string> kSubjectKinds = {"walker", "hand"};
const std::vector<std::string> kFaultKinds = {"radio_loss",    "radio_burst",    "switch_stuck_on",
                                              "switch_dead",   "motor_runaway",  "encoder_glitch",
                                              "cable_snap",    "serial_unplug",  "radio_unplug",
                                              "wire_corrupt",  "sensor_nan",     "can_unplug"};
const std::vector<std::string> kScriptKinds = {"start",  "stop", "reel", "manual_reel_start",
                                               "manual_reel_stop", "set"};
// Same numbering as core::HapticKind (the plant does not include core headers).
const std::vector<std::string> kHapticKinds = {"free_space", "constant_force", "spring", "damper"};

std::string stem_of(const std::string& path) {
  std::string s = path;
  const auto slash = s.find_last_of('/');
  if (slash != std::string::npos) s = s.substr(slash + 1);
  const auto dot = s.find_last_of('.');
  if (dot != std::string::npos && dot > 0) s = s.substr(0, dot);
  return s.empty() ? std::string("scenario") : s;
}

void read_rig(yc::Reader r, RigParams& p) {
  int kind = static_cast<int>(p.kind);
  if (r.opt_enum("kind", kind, kRigKinds)) p.kind = static_cast<RigKind>(kind);
  r.opt("spool_radius_m", p.spool_radius_m, yc::between(0.001, 0.2));
  r.opt("inertia_kgm2", p.inertia_kgm2, yc::Range{0.0, 1.0, true, false});
  r.opt("damping_Nms", p.damping_Nms, yc::between(0.0, 1.0));
  r.opt("motor_kt_Nm_A", p.motor_kt_Nm_A, yc::Range{0.0, 5.0, true, false});
  r.opt("motor_friction_Nm", p.motor_friction_Nm, yc::between(0.0, 5.0));
  r.opt("motor_current_lag_s", p.motor_current_lag_s, yc::between(0.0, 1.0));
  r.opt("motor_max_current_A", p.motor_max_current_A, yc::Range{0.0, 100.0, true, false});
  r.opt("brake_friction_Nm", p.brake_friction_Nm, yc::between(0.0, 5.0));
  r.opt("brake_max_torque_Nm", p.brake_max_torque_Nm, yc::Range{0.0, 100.0, true, false});
  r.opt("encoder_counts_per_rev", p.encoder_counts_per_rev, yc::between(1, 1 << 24));
  r.opt("cable_EA_N", p.cable_EA_N, yc::Range{0.0, 1e7, true, false});
  r.opt("cable_damping_ratio", p.cable_damping_ratio, yc::between(0.0, 2.0));
  r.opt("cable_initial_length_m", p.cable_initial_length_m, yc::Range{0.0, 100.0, true, false});
  if (p.brake_friction_Nm >= p.brake_max_torque_Nm) r.error("must be below brake_max_torque_Nm", "brake_friction_Nm");
  // Fig. 2.3c: only the force display's actuators come off the shaft; the
  // support bearing exists only then.
  int shaft = static_cast<int>(p.shaft);
  if (r.opt_enum("shaft", shaft, kShaftCouplings)) {
    p.shaft = static_cast<ShaftCoupling>(shaft);
    if (p.kind != RigKind::kForceDisplay && p.shaft != ShaftCoupling::kBoth)
      r.error("brake_only and motor_only need kind: force_display (Fig. 2.3c; the GPT's actuators stay on the shaft)",
              "shaft");
  }
  if (r.has("bearing_friction_Nm")) {
    r.opt("bearing_friction_Nm", p.bearing_friction_Nm, yc::between(0.0, 5.0));
    if (p.shaft == ShaftCoupling::kBoth)
      r.error("applies only with shaft: brake_only or motor_only (the support bearing of Fig. 2.3c)",
              "bearing_friction_Nm");
  }
  r.finish();
}

void read_subject(yc::Reader r, SubjectParams& p) {
  r.opt("mass_kg", p.mass_kg, yc::between(10.0, 300.0));
  r.opt("speed_m_s", p.speed_m_s, yc::Range{0.0, 3.0, true, false});
  r.opt("cadence_steps_min", p.cadence_steps_min, yc::between(20.0, 200.0));
  r.opt("stance_fraction", p.stance_fraction, yc::Range{0.5, 0.9, true, true});
  r.opt("paretic_propulsion_share", p.paretic_propulsion_share, yc::between(0.0, 1.0));
  const bool have_scale = r.opt("paretic_stance_scale", p.paretic_stance_scale, yc::Range{0.0, 1.5, true, false});
  r.opt("paretic_is_resisted", p.paretic_is_resisted);
  r.opt("walking_angle_rad", p.walking_angle_rad, yc::Range{-1.2, 1.2, false, false});
  r.opt("reaction_time_s", p.reaction_time_s, yc::between(0.0, 10.0));
  r.opt("stride_variability", p.stride_variability, yc::between(0.0, 0.2));
  r.opt("regulator_gain", p.regulator_gain, yc::between(0.0, 1.0));
  r.opt("max_propulsion_scale", p.max_propulsion_scale, yc::between(1.0, 5.0));
  r.opt("load_response_gain", p.load_response_gain, yc::between(0.0, 3.0));
  r.opt("load_response_lag_s", p.load_response_lag_s, yc::between(0.001, 0.5));
  r.opt("adaptation_rate", p.adaptation_rate, yc::between(0.0, 1.0));
  // The gait as a whole: heel strikes alternate every half stride, so each
  // leg's stance must outlast half a stride or both feet are off the ground
  // (a flight phase: running, not walking), and leave a swing.
  const double paretic_stance = p.stance_fraction * p.paretic_stance_scale;
  const double stride_s = 120.0 / std::max(1.0, p.cadence_steps_min);
  if (paretic_stance <= 0.5) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "paretic stance = stance_fraction × paretic_stance_scale = %.3g of the stride, at most half a "
                  "stride: both feet would be off the ground for %.0f ms per stride (a flight phase; walking "
                  "keeps a foot down); use stance_fraction × paretic_stance_scale > 0.5",
                  paretic_stance, (0.5 - paretic_stance) * stride_s * 1000.0);
    r.error(msg, have_scale ? "paretic_stance_scale" : "stance_fraction");
  } else if (paretic_stance >= 0.9) {
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "paretic stance = stance_fraction × paretic_stance_scale = %.3g of the stride leaves a swing "
                  "of %.0f ms; keep it below 0.9 (a swing of more than 10 %% of the stride)",
                  paretic_stance, (1.0 - paretic_stance) * stride_s * 1000.0);
    r.error(msg, have_scale ? "paretic_stance_scale" : "stance_fraction");
  }
  r.finish();
}

void read_walk(yc::Reader r, WalkPlan& p) {
  int kind = static_cast<int>(p.kind);
  if (r.opt_enum("kind", kind, kSubjectKinds)) p.kind = static_cast<SubjectKind>(kind);
  r.opt("start_x_m", p.start_x_m, yc::between(0.0, 10.0));
  r.opt("distance_m", p.distance_m, yc::Range{0.0, 100.0, true, false});
  r.opt("detach_delay_s", p.detach_delay_s, yc::between(0.0, 60.0));
  r.opt("return_speed_m_s", p.return_speed_m_s, yc::Range{0.0, 3.0, true, false});
  r.opt("hand_speed_m_s", p.hand_speed_m_s, yc::Range{0.0, 3.0, true, false});
  r.opt("hand_travel_m", p.hand_travel_m, yc::Range{0.0, 10.0, true, false});
  r.opt("hand_pause_s", p.hand_pause_s, yc::between(0.0, 60.0));
  r.opt("hand_speed_step_m_s", p.hand_speed_step_m_s, yc::between(0.0, 1.0));
  r.finish();
}

void read_sensors(yc::Reader r, SensorParams& p) {
  r.opt("radio_rate_Hz", p.radio_rate_Hz, yc::Range{0.0, 1000.0, true, false});
  r.opt("radio_latency_s", p.radio_latency_s, yc::between(0.0, 1.0));
  r.opt("radio_latency_jitter_s", p.radio_latency_jitter_s, yc::between(0.0, 0.5));
  r.opt("radio_loss_rate", p.radio_loss_rate, yc::between(0.0, 1.0));
  r.opt("heel_switch_delay_s", p.heel_switch_delay_s, yc::between(0.0, 0.5));
  r.opt("heel_switch_delay_sd_s", p.heel_switch_delay_sd_s, yc::between(0.0, 0.2));
  r.opt("toe_switch_lead_s", p.toe_switch_lead_s, yc::between(-0.2, 0.2));
  r.opt("toe_switch_lead_sd_s", p.toe_switch_lead_sd_s, yc::between(0.0, 0.2));
  r.opt("encoder_rate_Hz", p.encoder_rate_Hz, yc::Range{0.0, 100000.0, true, false});
  r.opt("sonar_rate_Hz", p.sonar_rate_Hz, yc::Range{0.0, 1000.0, true, false});
  r.opt("sonar_resolution_m", p.sonar_resolution_m, yc::Range{0.0, 1.0, true, false});
  r.opt("load_cell_rate_Hz", p.load_cell_rate_Hz, yc::between(0.0, 100000.0));  // 0: the rig has no load cell
  r.opt("load_cell_noise_N", p.load_cell_noise_N, yc::between(0.0, 100.0));
  r.finish();
}

bool uses_value(FaultKind k) {
  return k == FaultKind::kRadioLoss || k == FaultKind::kMotorRunaway || k == FaultKind::kEncoderGlitch ||
         k == FaultKind::kWireCorrupt;
}
bool uses_mask(FaultKind k) { return k == FaultKind::kSwitchStuckOn || k == FaultKind::kSwitchDead; }

// A 12-bit switch mask: decimal, 0x hex or 0b binary (YAML ints as people write masks).
bool read_mask(yc::Reader& r, long long& out) {
  std::string text;
  if (!r.opt("mask", text)) return false;
  int base = 10;
  std::size_t skip = 0;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) base = 16, skip = 2;
  else if (text.size() > 2 && text[0] == '0' && (text[1] == 'b' || text[1] == 'B')) base = 2, skip = 2;
  long long v = 0;
  const char* b = text.data() + skip;
  const char* e = text.data() + text.size();
  auto res = std::from_chars(b, e, v, base);
  if (text.empty() || b == e || res.ec != std::errc() || res.ptr != e || v < 0) {
    r.error("expected a switch mask (non-negative integer, 0x.. or 0b..), got '" + text + "'", "mask");
    return false;
  }
  if (v > 0x0FFF) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "mask 0x%llX has bits beyond the 12 switches (max 0xFFF)", v);
    r.error(buf, "mask");
    return false;
  }
  out = v;
  return true;
}

bool read_fault(yc::Reader& r, FaultEvent& f) {
  const bool ok_t = r.get("t_s", f.t_s, yc::at_least(0.0));
  r.opt("duration_s", f.duration_s, yc::at_least(0.0));
  int kind = 0;
  const bool ok_kind = r.get_enum("kind", kind, kFaultKinds);
  if (ok_kind) f.kind = static_cast<FaultKind>(kind);
  const bool has_value = r.has("value");
  const bool has_mask = r.has("mask");
  bool ok_value = true;
  if (ok_kind && has_value && !uses_value(f.kind)) {
    r.opt("value", f.value);
    r.error(std::string("'value' does not apply to fault kind ") + kFaultKinds[kind], "value");
    ok_value = false;
  } else if (ok_kind && (f.kind == FaultKind::kRadioLoss || f.kind == FaultKind::kWireCorrupt)) {
    ok_value = r.get("value", f.value, yc::between(0.0, 1.0));
  } else if (ok_kind && f.kind == FaultKind::kMotorRunaway) {
    ok_value = r.get("value", f.value, yc::Range{-100.0, 0.0, false, true});
  } else if (ok_kind && f.kind == FaultKind::kEncoderGlitch) {
    int counts = 0;
    ok_value = r.get("value", counts, yc::between(-(1 << 30), 1 << 30));
    if (ok_value && counts == 0) {
      r.error("an encoder glitch of 0 counts does nothing", "value");
      ok_value = false;
    }
    f.value = counts;
  } else {
    r.opt("value", f.value);  // kind unknown: consume, the kind error is reported
  }
  bool ok_mask = true;
  long long mask = 0;
  if (ok_kind && has_mask && !uses_mask(f.kind)) {
    read_mask(r, mask);
    r.error(std::string("'mask' applies only to switch_stuck_on and switch_dead, not ") + kFaultKinds[kind], "mask");
    ok_mask = false;
  } else if (ok_kind && uses_mask(f.kind)) {
    if (!has_mask) {
      r.error("a switch fault needs 'mask' (12-bit switch mask, frame.hpp layout)", nullptr);
      ok_mask = false;
    } else {
      ok_mask = read_mask(r, mask);
      if (ok_mask && mask == 0) {
        r.error("a switch fault needs a non-zero 12-bit mask", "mask");
        ok_mask = false;
      }
    }
  } else if (has_mask) {
    read_mask(r, mask);
  } else {
    std::string dummy;
    r.opt("mask", dummy);
  }
  f.mask = static_cast<std::uint16_t>(mask);
  if (ok_kind && f.kind == FaultKind::kCableSnap && f.duration_s != 0.0) {
    r.error("a cable snap is permanent: duration_s must be 0", "duration_s");
    ok_mask = false;
  }
  r.finish();
  return ok_t && ok_kind && ok_value && ok_mask;
}

bool read_command(yc::Reader& r, ScriptCommand& c, const ScriptCheck& check) {
  const bool ok_t = r.get("t_s", c.t_s, yc::at_least(0.0));
  int kind = 0;
  const bool ok_kind = r.get_enum("command", kind, kScriptKinds);
  if (ok_kind) c.kind = static_cast<ScriptKind>(kind);
  const bool is_start = ok_kind && c.kind == ScriptKind::kStart;
  const bool is_set = ok_kind && c.kind == ScriptKind::kSet;
  bool ok = ok_t && ok_kind;
  const char* cmd = ok_kind ? kScriptKinds[kind].c_str() : "?";
  auto not_for = [&](const char* key) {
    if (ok_kind && r.has(key)) {
      r.error(std::string("'") + key + "' does not apply to command " + cmd, key);
      ok = false;
    }
  };
  if (!is_start) {
    not_for("subject");
    not_for("force_N");
    not_for("percent_bl");
    not_for("baseline_N");
    not_for("haptic");
    not_for("stiffness_N_m");
    not_for("damping_Ns_m");
  }
  if (!is_set) {
    not_for("param");
    not_for("value");
  }
  // Consume keys (with type checks) in any case so that finish() reports only truly unknown ones.
  ok = r.opt("subject", c.subject, yc::at_least(0)) || !r.has("subject") ? ok : false;
  double force_N = 0.0, percent_bl = 0.0, baseline_N = 0.0;
  const bool has_force = r.has("force_N"), has_pct = r.has("percent_bl"), has_base = r.has("baseline_N");
  if (has_force && !r.opt("force_N", force_N, yc::between(0.0, 1000.0))) ok = false;
  if (has_pct && !r.opt("percent_bl", percent_bl, yc::between(0.0, 100.0))) ok = false;
  if (has_base && !r.opt("baseline_N", baseline_N, yc::Range{0.0, 1000.0, true, false})) ok = false;
  if (!has_force) r.opt("force_N", force_N);
  if (!has_pct) r.opt("percent_bl", percent_bl);
  if (!has_base) r.opt("baseline_N", baseline_N);
  // Force-display haptic element (start only; bounds of core::ParamBounds).
  int haptic = 0;
  double stiffness_N_m = 0.0, damping_Ns_m = 0.0;
  if (r.has("haptic")) {
    if (r.opt_enum("haptic", haptic, kHapticKinds)) {
      if (is_start) c.haptic = static_cast<std::uint8_t>(haptic);
    } else {
      ok = false;
    }
  }
  if (r.has("stiffness_N_m")) {
    if (r.opt("stiffness_N_m", stiffness_N_m, yc::between(0.0, 1e5))) {
      if (is_start) c.stiffness_N_m = stiffness_N_m;
    } else {
      ok = false;
    }
  }
  if (r.has("damping_Ns_m")) {
    if (r.opt("damping_Ns_m", damping_Ns_m, yc::between(0.0, 1e4))) {
      if (is_start) c.damping_Ns_m = damping_Ns_m;
    } else {
      ok = false;
    }
  }
  if (is_start) {
    if (has_force && has_pct) {
      r.error("give the start force either as force_N or as percent_bl + baseline_N, not both", "percent_bl");
      ok = false;
    } else if (has_pct && !has_base) {
      r.error("percent_bl needs baseline_N", "percent_bl");
      ok = false;
    } else if (has_base && !has_pct) {
      r.error("baseline_N without percent_bl", "baseline_N");
      ok = false;
    } else if (!has_force && !has_pct) {
      r.error("start needs force_N or percent_bl + baseline_N", nullptr);
      ok = false;
    } else if (has_pct) {
      // percent × baseline / 100 (in this order: 40 × 140 / 100 = 56 exactly).
      c.force_N = percent_bl * baseline_N / 100.0;
    } else {
      c.force_N = force_N;
    }
  }
  int param = 0;
  if (is_set) {
    (void)param;
    if (!r.get("param", c.param)) ok = false;
    if (!r.get("value", c.value)) ok = false;
  } else {
    std::string dummy;
    r.opt("param", dummy);
    double v = 0.0;
    r.opt("value", v);
  }
  int expect = 0;
  if (r.opt_enum("expect", expect, {"accepted", "rejected"})) c.expect_rejected = expect == 1;
  else if (r.has("expect")) ok = false;
  if (ok && check) {
    const std::string why = check(c);
    if (!why.empty()) {
      r.error(why, is_set ? "param" : "command");
      ok = false;
    }
  }
  r.finish();
  return ok;
}

// ---- the script, one command at a time ------------------------------------
//
// yaml-cpp's tree costs about 3 KB per script command (a 10^4-command
// scenario peaked at 59 MB while loading). A streaming pass over the text
// with yaml-cpp's event parser (no tree) finds where each element of the
// top-level block sequence `script:` starts; each element is then parsed on
// its own, and the rest of the document with the sequence replaced by `[]`
// and as many newlines, so that every line and column stays where it was.
// Anything unusual (anchors or aliases, a flow-style or repeated `script`,
// an element that is not a plain mapping, more than one document) falls back
// to parsing the whole document as one tree, which then also reports any
// error with its usual words.

struct ScriptSplit {
  struct Element {
    std::size_t pos = 0, end = 0;  ///< byte range [pos, end) of the element's text
    int line = 0, column = 0;      ///< 0-based position of `pos`
  };
  std::vector<Element> elements;
  std::size_t seq_pos = 0, seq_end = 0;  ///< byte range of the whole sequence
};

class ScriptFinder : public YAML::EventHandler {
 public:
  bool usable = true;
  int script_keys = 0;
  bool in_script = false, after_script = false;
  std::size_t next_key_pos = std::string::npos;  ///< the first top-level key after the script
  ScriptSplit split;

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override {
    if (depth_ == 1 && expect_key_) key_.clear();
    node(m, a, false, false);
  }
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override { usable = false; }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string& v) override {
    if (depth_ == 1 && expect_key_) key_ = v;
    node(m, a, false, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value style) override {
    if (depth_ == 1 && !expect_key_ && key_ == "script") {
      if (style == YAML::EmitterStyle::Flow) usable = false;
      in_script = true;
      split.seq_pos = static_cast<std::size_t>(m.pos);
      // An indentless sequence (`-` under the key's own column) would leave
      // `[]` where a key belongs.
      if (m.column <= key_column_) usable = false;
    }
    node(m, a, true, false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a, YAML::EmitterStyle::value) override {
    node(m, a, true, true);
  }
  void OnMapEnd() override { close(); }

 private:
  void node(const YAML::Mark& m, YAML::anchor_t anchor, bool container, bool map) {
    if (anchor != YAML::NullAnchor) usable = false;
    if (depth_ == 0 && !map) usable = false;  // top level not a mapping: the tree reports it
    if (depth_ == 1) {
      if (expect_key_) {
        if (container) usable = false;  // a complex key
        if (after_script && next_key_pos == std::string::npos) next_key_pos = static_cast<std::size_t>(m.pos);
        if (key_ == "script") {
          ++script_keys;
          key_column_ = m.column;
        }
      } else if (!container) {
        if (key_ == "script") usable = false;  // `script:` without a block sequence
      }
      if (!container) expect_key_ = !expect_key_;
      else if (expect_key_) expect_key_ = false;
    } else if (depth_ == 2 && in_script) {
      split.elements.push_back({static_cast<std::size_t>(m.pos), 0, m.line, m.column});
    }
    if (container) ++depth_;
  }
  void close() {
    --depth_;
    if (depth_ == 1) {
      expect_key_ = true;
      if (in_script) {
        in_script = false;
        after_script = true;
      }
    }
  }
  int depth_ = 0;
  int key_column_ = 0;
  bool expect_key_ = true;
  std::string key_;
};

/// The element ranges of `script:`, or nullopt when the whole tree must be
/// parsed (see above). Each element ends at the last line break before the
/// next element (or the next top-level key, or the end of the text).
std::optional<ScriptSplit> split_script(const std::string& text) {
  ScriptFinder f;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    if (!parser.HandleNextDocument(f)) return std::nullopt;
    ScriptFinder second;
    if (parser.HandleNextDocument(second)) return std::nullopt;  // a second document
  } catch (const YAML::Exception&) {
    return std::nullopt;  // the tree parse reports the syntax error
  }
  if (!f.usable || f.script_keys != 1 || f.split.elements.empty()) return std::nullopt;
  ScriptSplit& s = f.split;
  const std::size_t stop = f.next_key_pos == std::string::npos ? text.size() : f.next_key_pos;
  // Marks must be byte offsets into `text` (they are for UTF-8 input without
  // a byte-order mark): check each element's line and column against them.
  std::size_t line = 0, line_start = 0, scanned = 0;
  auto locate = [&](std::size_t pos) {
    for (; scanned < pos && scanned < text.size(); ++scanned) {
      if (text[scanned] == '\n') {
        ++line;
        line_start = scanned + 1;
      }
    }
  };
  for (std::size_t i = 0; i < s.elements.size(); ++i) {
    ScriptSplit::Element& e = s.elements[i];
    if (e.pos >= text.size() || (i > 0 && e.pos <= s.elements[i - 1].pos)) return std::nullopt;
    locate(e.pos);
    if (static_cast<int>(line) != e.line || static_cast<int>(e.pos - line_start) != e.column) return std::nullopt;
    const std::size_t next = i + 1 < s.elements.size() ? s.elements[i + 1].pos : stop;
    if (next == text.size() && i + 1 == s.elements.size()) {
      e.end = text.size();
    } else {
      const std::size_t nl = text.rfind('\n', next == 0 ? 0 : next - 1);
      if (nl == std::string::npos || nl < e.pos) return std::nullopt;  // two elements on one line
      e.end = nl + 1;
    }
  }
  if (s.seq_pos > s.elements.front().pos) return std::nullopt;
  s.seq_end = s.elements.back().end;
  return s;
}

/// One script element's text, padded to its column, as its own document
/// (marks shifted by `e.line` lines); a null node (not a map) when it is not
/// a flat mapping of scalars without problems of its own.
YAML::Node parse_element(const std::string& text, const ScriptSplit::Element& e, const std::string& file) {
  std::string t(static_cast<std::size_t>(e.column), ' ');
  t.append(text, e.pos, e.end - e.pos);
  yc::ErrorList errs;
  YAML::Node n = yc::parse_string(t, file, errs);
  if (!errs.empty() || !n.IsMap() || n.size() == 0) return YAML::Node();
  // A command is a flat mapping of scalars; anything nested is left to the
  // whole tree (whose depth limit counts from the document's root).
  for (const auto& kv : n) {
    if (!kv.first.IsScalar() || !(kv.second.IsScalar() || kv.second.IsNull())) return YAML::Node();
  }
  return n;
}

Scenario from_node(const YAML::Node& root, const std::string& file, yc::ErrorList& errs, const ScriptCheck& check,
                   const std::string* text = nullptr, const ScriptSplit* split = nullptr,
                   bool* split_failed = nullptr) {
  Scenario s;
  s.source = file;
  s.name = stem_of(file);
  yc::Reader r(root, file, "", errs);
  r.opt("name", s.name);
  r.opt("description", s.description);
  if (r.has("seed")) {
    std::string seed_text;
    r.opt("seed", seed_text);
    const char* b = seed_text.data();
    const char* e = b + seed_text.size();
    std::uint64_t v = 0;
    auto res = std::from_chars(b, e, v, 10);
    if (seed_text.empty() || res.ec != std::errc() || res.ptr != e) {
      r.error("expected an unsigned 64-bit integer, got '" + seed_text + "'", "seed");
    } else {
      s.seed = v;
    }
  } else {
    r.opt("seed", s.name);  // mark consumed (absent)
  }
  const bool have_end = r.get("end_time_s", s.end_time_s, yc::Range{0.0, 1e6, true, false});
  read_rig(r.child("rig"), s.rig);
  read_subject(r.child("subject"), s.subject);
  read_walk(r.child("walk"), s.walk);
  read_sensors(r.child("sensors"), s.sensors);

  auto faults = r.sequence("faults");
  for (auto& fr : faults) {
    FaultEvent f;
    const bool ok = read_fault(fr, f);
    if (ok && have_end && f.t_s > s.end_time_s) fr.error("fault starts after end_time_s", "t_s");
    s.faults.push_back(f);
  }
  std::stable_sort(s.faults.begin(), s.faults.end(),
                   [](const FaultEvent& a, const FaultEvent& b) { return a.t_s < b.t_s; });

  double last_t = -1.0;
  auto one_command = [&](yc::Reader& cr) {
    ScriptCommand c;
    const bool ok = read_command(cr, c, check);
    if (cr.has("t_s") && ok) {
      if (c.t_s < last_t) cr.error("script is not sorted by time (previous command at t_s = " +
                                       std::to_string(last_t) + ")", "t_s");
      if (have_end && c.t_s > s.end_time_s) cr.error("command after end_time_s", "t_s");
      last_t = std::max(last_t, c.t_s);
    }
    s.script.push_back(c);
  };
  if (split == nullptr) {
    auto cmds = r.sequence("script");
    for (auto& cr : cmds) one_command(cr);
  } else {
    (void)r.sequence("script");  // the `[]` left in its place: consumed
    s.script.reserve(split->elements.size());
    for (std::size_t i = 0; i < split->elements.size(); ++i) {
      const ScriptSplit::Element& e = split->elements[i];
      YAML::Node node = parse_element(*text, e, file);
      if (!node.IsMap()) {
        *split_failed = true;  // the caller parses the whole tree instead
        return s;
      }
      yc::ErrorList mine;
      yc::Reader cr(node, file, "script[" + std::to_string(i) + "]", mine);
      one_command(cr);
      for (yc::Issue is : mine.issues()) {
        if (is.line > 0) is.line += e.line;
        errs.add(std::move(is));
      }
    }
  }
  r.finish();
  return s;
}

Scenario load_split(const std::string& text, const ScriptSplit& split, const std::string& file, yc::ErrorList& errs,
                    const ScriptCheck& check, bool& failed);

/// Parse and load `text`, one script command at a time when split_script()
/// allows it (the result and every message are the same either way).
Scenario load_text(const std::string& text, const std::string& file, yc::ErrorList& errs, const ScriptCheck& check) {
  std::optional<ScriptSplit> split = split_script(text);
  if (split) {
    // Every element must parse as a plain mapping on its own, and the rest
    // of the document without errors of its own; else the tree.
    yc::ErrorList mine;
    bool failed = false;
    Scenario s = load_split(text, *split, file, mine, check, failed);
    if (!failed) {
      for (const yc::Issue& is : mine.issues()) errs.add(is);
      return s;
    }
  }
  YAML::Node root = yc::parse_string(text, file, errs);
  if (!errs.empty()) return {};
  return from_node(root, file, errs, check);
}

Scenario load_split(const std::string& text, const ScriptSplit& split, const std::string& file, yc::ErrorList& errs,
                    const ScriptCheck& check, bool& failed) {
  std::string rest;
  rest.reserve(split.seq_pos + 2 + (text.size() - split.seq_end) + 64);
  rest.append(text, 0, split.seq_pos);
  rest += "[]";
  rest.append(static_cast<std::size_t>(std::count(text.begin() + static_cast<std::ptrdiff_t>(split.seq_pos),
                                                  text.begin() + static_cast<std::ptrdiff_t>(split.seq_end), '\n')),
              '\n');
  rest.append(text, split.seq_end, std::string::npos);
  YAML::Node root = yc::parse_string(rest, file, errs);
  if (!errs.empty()) {
    failed = true;
    return {};
  }
  return from_node(root, file, errs, check, &text, &split, &failed);
}

// ---- canonical YAML writer --------------------------------------------------

std::string num(double v) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

/// Writes `key: value` pairs into yaml-cpp's emitter; numbers are plain
/// scalars in num()'s form, text goes through yamlcheck::emit_text.
struct Out {
  YAML::Emitter& e;
  Out& real(const char* key, double v) {
    e << YAML::Key << key << YAML::Value << num(v);
    return *this;
  }
  template <class T>
  Out& val(const char* key, const T& v) {
    e << YAML::Key << key << YAML::Value << v;
    return *this;
  }
  Out& text(const char* key, const std::string& v) {
    e << YAML::Key << key << YAML::Value;
    yc::emit_text(e, v);
    return *this;
  }
  Out& begin(const char* key, bool flow = false) {
    e << YAML::Key << key << YAML::Value;
    if (flow) e << YAML::Flow;
    e << YAML::BeginMap;
    return *this;
  }
  Out& end() {
    e << YAML::EndMap;
    return *this;
  }
};

}  // namespace

const char* to_string(ScriptKind k) noexcept {
  switch (k) {
    case ScriptKind::kStart: return "start";
    case ScriptKind::kStop: return "stop";
    case ScriptKind::kReel: return "reel";
    case ScriptKind::kManualReelStart: return "manual_reel_start";
    case ScriptKind::kManualReelStop: return "manual_reel_stop";
    case ScriptKind::kSet: return "set";
  }
  return "?";
}

const char* to_string(ShaftCoupling c) noexcept {
  const auto k = static_cast<std::size_t>(c);
  return k < kShaftCouplings.size() ? kShaftCouplings[k].c_str() : "unknown";
}

const char* to_string(FaultKind k) noexcept {
  switch (k) {
    case FaultKind::kRadioLoss: return "radio_loss";
    case FaultKind::kRadioBurst: return "radio_burst";
    case FaultKind::kSwitchStuckOn: return "switch_stuck_on";
    case FaultKind::kSwitchDead: return "switch_dead";
    case FaultKind::kMotorRunaway: return "motor_runaway";
    case FaultKind::kEncoderGlitch: return "encoder_glitch";
    case FaultKind::kCableSnap: return "cable_snap";
    case FaultKind::kSerialUnplug: return "serial_unplug";
    case FaultKind::kRadioUnplug: return "radio_unplug";
    case FaultKind::kWireCorrupt: return "wire_corrupt";
    case FaultKind::kSensorNaN: return "sensor_nan";
    case FaultKind::kCanUnplug: return "can_unplug";
  }
  return "?";
}

Scenario load_scenario(const std::string& path, const ScriptCheck& check) {
  yc::ErrorList errs;
  std::string text;
  if (!yc::read_file(path, text, errs)) throw yc::LoadError(std::move(errs));
  Scenario s = load_text(text, path, errs, check);
  if (!errs.empty()) throw yc::LoadError(std::move(errs));
  return s;
}

Scenario load_scenario_string(const std::string& text, const std::string& display_name,
                              const ScriptCheck& check) {
  yc::ErrorList errs;
  Scenario s = load_text(text, display_name, errs, check);
  if (!errs.empty()) throw yc::LoadError(std::move(errs));
  return s;
}

Scenario default_scenario() {
  Scenario s;  // rig, subject, walk, sensors: struct defaults (GPT rig §3.3.2, healthy walker)
  s.name = "default";
  s.description =
      "One trial at 40 % of a 140 N baseline (56 N, Table 3.3) by a healthy walker over the 10 m "
      "walkway (section 3.4): start, stop after the walk, detach, reel, end when the cable is in.";
  s.source = "<embedded default scenario>";
  s.seed = 1;
  // Walk: Start at 1.0 s + reaction 0.5 s; nominal 10 m at 1.2 m/s ≈ 8.3 s. The plant's walker
  // (gait start, stopping steps, speed sag under 56 N) was measured to end the walk at ≈ 13.4 s and
  // to detach at ≈ 15.4 s (walk end + detach_delay_s = 2 s; plant + control core, 2026-12-12).
  // Stop at 19.0 s ≥ 1.5 s + 2 × 8.3 s (twice the nominal walk); Reel at 22.0 s, after detaching.
  // Reel: 10 m of cable at v_des·r = 25.13 s⁻¹ × 0.0159 m ≈ 0.40 m/s (eq. 3.3.1) = 25 s, +20 %
  // → in by ≈ 52 s; end at 55 s.
  s.end_time_s = 55.0;
  ScriptCommand start;
  start.t_s = 1.0;
  start.kind = ScriptKind::kStart;
  start.subject = 0;
  start.force_N = 40.0 * 140.0 / 100.0;  // 40 % BL of 140 N (§3.4.1) = 56 N
  ScriptCommand stop;
  stop.t_s = 19.0;
  stop.kind = ScriptKind::kStop;
  ScriptCommand reel;
  reel.t_s = 22.0;
  reel.kind = ScriptKind::kReel;
  s.script = {start, stop, reel};
  return s;
}

std::string to_yaml(const Scenario& s) {
  YAML::Emitter e;
  Out o{e};
  e << YAML::Comment("canonical scenario (gpt::plant::to_yaml); source is not part of the values");
  e << YAML::BeginMap;
  o.text("name", s.name).text("description", s.description).val("seed", s.seed).real("end_time_s", s.end_time_s);
  const RigParams& g = s.rig;
  o.begin("rig")
      .val("kind", kRigKinds[static_cast<std::size_t>(g.kind)])
      .real("spool_radius_m", g.spool_radius_m)
      .real("inertia_kgm2", g.inertia_kgm2)
      .real("damping_Nms", g.damping_Nms)
      .real("motor_kt_Nm_A", g.motor_kt_Nm_A)
      .real("motor_friction_Nm", g.motor_friction_Nm)
      .real("motor_current_lag_s", g.motor_current_lag_s)
      .real("motor_max_current_A", g.motor_max_current_A)
      .real("brake_friction_Nm", g.brake_friction_Nm)
      .real("brake_max_torque_Nm", g.brake_max_torque_Nm)
      .val("encoder_counts_per_rev", g.encoder_counts_per_rev)
      .real("cable_EA_N", g.cable_EA_N)
      .real("cable_damping_ratio", g.cable_damping_ratio)
      .real("cable_initial_length_m", g.cable_initial_length_m)
      .end();
  const SubjectParams& p = s.subject;
  o.begin("subject")
      .real("mass_kg", p.mass_kg)
      .real("speed_m_s", p.speed_m_s)
      .real("cadence_steps_min", p.cadence_steps_min)
      .real("stance_fraction", p.stance_fraction)
      .real("paretic_propulsion_share", p.paretic_propulsion_share)
      .real("paretic_stance_scale", p.paretic_stance_scale)
      .val("paretic_is_resisted", p.paretic_is_resisted)
      .real("walking_angle_rad", p.walking_angle_rad)
      .real("reaction_time_s", p.reaction_time_s)
      .real("stride_variability", p.stride_variability)
      .real("regulator_gain", p.regulator_gain)
      .real("max_propulsion_scale", p.max_propulsion_scale)
      .real("load_response_gain", p.load_response_gain)
      .real("load_response_lag_s", p.load_response_lag_s)
      .real("adaptation_rate", p.adaptation_rate)
      .end();
  const WalkPlan& w = s.walk;
  o.begin("walk")
      .val("kind", kSubjectKinds[static_cast<std::size_t>(w.kind)])
      .real("start_x_m", w.start_x_m)
      .real("distance_m", w.distance_m)
      .real("detach_delay_s", w.detach_delay_s)
      .real("return_speed_m_s", w.return_speed_m_s)
      .real("hand_speed_m_s", w.hand_speed_m_s)
      .real("hand_travel_m", w.hand_travel_m)
      .real("hand_pause_s", w.hand_pause_s)
      .end();
  const SensorParams& n = s.sensors;
  o.begin("sensors")
      .real("radio_rate_Hz", n.radio_rate_Hz)
      .real("radio_latency_s", n.radio_latency_s)
      .real("radio_latency_jitter_s", n.radio_latency_jitter_s)
      .real("radio_loss_rate", n.radio_loss_rate)
      .real("heel_switch_delay_s", n.heel_switch_delay_s)
      .real("heel_switch_delay_sd_s", n.heel_switch_delay_sd_s)
      .real("toe_switch_lead_s", n.toe_switch_lead_s)
      .real("toe_switch_lead_sd_s", n.toe_switch_lead_sd_s)
      .real("encoder_rate_Hz", n.encoder_rate_Hz)
      .real("sonar_rate_Hz", n.sonar_rate_Hz)
      .real("sonar_resolution_m", n.sonar_resolution_m)
      .real("load_cell_rate_Hz", n.load_cell_rate_Hz)
      .real("load_cell_noise_N", n.load_cell_noise_N)
      .end();
  // faults: and script: are block sequences of one-line flow maps ([] when empty).
  e << YAML::Key << "faults" << YAML::Value;
  if (s.faults.empty()) e << YAML::Flow;
  e << YAML::BeginSeq;
  for (const FaultEvent& f : s.faults) {
    e << YAML::Flow << YAML::BeginMap;
    o.real("t_s", f.t_s).real("duration_s", f.duration_s).val("kind", to_string(f.kind));
    if (f.kind == FaultKind::kEncoderGlitch) o.val("value", static_cast<long long>(f.value));
    else if (uses_value(f.kind)) o.real("value", f.value);
    if (uses_mask(f.kind)) {
      char b[16];
      std::snprintf(b, sizeof b, "0x%03X", static_cast<unsigned>(f.mask));
      o.val("mask", b);
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "script" << YAML::Value;
  if (s.script.empty()) e << YAML::Flow;
  e << YAML::BeginSeq;
  for (const ScriptCommand& c : s.script) {
    e << YAML::Flow << YAML::BeginMap;
    o.real("t_s", c.t_s).val("command", to_string(c.kind));
    if (c.kind == ScriptKind::kStart) {
      o.val("subject", c.subject).real("force_N", c.force_N);
      if (c.haptic != 0 || c.stiffness_N_m != 0.0 || c.damping_Ns_m != 0.0)
        o.val("haptic", kHapticKinds[c.haptic < kHapticKinds.size() ? c.haptic : 0])
            .real("stiffness_N_m", c.stiffness_N_m)
            .real("damping_Ns_m", c.damping_Ns_m);
    }
    if (c.kind == ScriptKind::kSet) o.text("param", c.param).real("value", c.value);
    if (c.expect_rejected) o.val("expect", "rejected");
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::EndMap;
  if (!e.good()) throw std::logic_error("plant::to_yaml: YAML emitter: " + e.GetLastError());
  return std::string(e.c_str(), e.size()) + "\n";
}

}  // namespace gpt::plant
