// rig.hpp — a tiny deterministic test rig around gpt::core::Controller:
// builds SensorFrames from a "true" shaft speed and switch mask, one tick at
// a time, with the radio and the encoder able to go silent.
#pragma once

#include <cmath>
#include <cstdint>

#include "gpt/core/controller.hpp"

namespace gpt::core::test {

inline constexpr std::uint16_t kR = 0x0001;    // one resisted metatarsal switch
inline constexpr std::uint16_t kUR = 0x0040;   // one unresisted metatarsal switch
inline constexpr std::uint16_t kBoth = kR | kUR;
inline constexpr std::uint16_t kNone = 0;

struct Rig {
  explicit Rig(const Params& prm = Params{}) : p(prm), c(prm) {}

  Params p;
  Controller c;
  double t = 0.0;
  double dt = 0.001;
  double theta_true = 0.0;
  double omega_true = 0.0;
  std::uint16_t switches = kBoth;
  bool radio_alive = true;
  bool encoder_alive = true;
  double sonar_m = 0.0;
  bool sonar_alive = true;
  std::uint32_t seq = 0;
  SensorFrame f{};
  std::uint32_t frames = 0;

  SensorFrame frame() {
    f.t_s = t;
    if (radio_alive) {
      f.switches = switches;
      f.switches_stamp_s = t;
      f.radio_frames = ++frames;
    }
    if (encoder_alive) {
      f.encoder_counts = static_cast<std::int32_t>(
          std::lround(theta_true * p.spool.encoder_counts_per_rev / 6.283185307179586));
      f.encoder_stamp_s = t;
    }
    if (sonar_alive) {
      f.sonar_m = sonar_m;
      f.sonar_stamp_s = t;
    }
    return f;
  }

  const ControlOutput& tick(const OperatorCommand& cmd = OperatorCommand{}) {
    t += dt;
    theta_true += omega_true * dt;
    const SensorFrame fr = frame();
    return c.step(fr, cmd, dt);
  }
  const ControlOutput& run(double secs) {
    const int n = static_cast<int>(std::lround(secs / dt));
    for (int i = 0; i < n - 1; ++i) tick();
    return tick();
  }

  OperatorCommand cmd(CommandKind k, double force_N = 0.0) {
    OperatorCommand o;
    o.kind = k;
    o.seq = ++seq;
    o.force_N = force_N;
    o.subject = 7;
    return o;
  }
  OperatorCommand set_param(ParamId id, double v) {
    OperatorCommand o = cmd(CommandKind::kSetParam);
    o.param = id;
    o.value = v;
    return o;
  }
};

/// One tick with a fresh load-cell sample of `tension_N`.
inline const ControlOutput& tick_lc(Rig& r, double tension_N, const OperatorCommand& cmd = OperatorCommand{}) {
  r.f.load_cell_N = tension_N;
  r.f.load_cell_stamp_s = r.t + r.dt;
  return r.tick(cmd);
}

/// The reason of the state change to Idle in this output (-1: none).
inline long reason_to_idle(const ControlOutput& o) {
  for (int i = 0; i < o.n_events; ++i) {
    const Event& e = o.events[i];
    if (e.kind == EventKind::kStateChanged && e.b == static_cast<std::uint8_t>(State::kIdle)) return e.bits;
  }
  return -1;
}

/// Counts the accepted/rejected events for `seq` in one output.
inline int command_events(const ControlOutput& o, std::uint32_t seq, bool* accepted = nullptr,
                          RejectReason* why = nullptr) {
  int n = 0;
  for (int i = 0; i < o.n_events; ++i) {
    const Event& e = o.events[i];
    if ((e.kind == EventKind::kCommandAccepted || e.kind == EventKind::kCommandRejected) && e.seq == seq) {
      ++n;
      if (accepted) *accepted = e.kind == EventKind::kCommandAccepted;
      if (why) *why = static_cast<RejectReason>(e.b);
    }
  }
  return n;
}

}  // namespace gpt::core::test
