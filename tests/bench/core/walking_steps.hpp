// walking_steps.hpp — the step loop both control-step benchmarks run
// (bench_core_step under Google Benchmark, gpt_bench_step for tools/bench):
// one gpt::core::Controller::step at 1 kHz in a walking-like pattern.
//
// The pattern: a 1.1 s stride (stance 60 %, double support 10 % each, §3.2 /
// NOTES "Gait"), radio frames at 100 Hz (§3.3.1), the encoder every tick
// (4000 counts/rev, Table 2.1), the person walking away at ~1 m/s of cable
// (63 rad/s at r = 1.59 cm, §3.3.2). Resistance is on at 56 N (40 % of the
// 140 N baseline, §3.4.1).
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "gpt/core/controller.hpp"

namespace gpt::bench {

/// n ticks of the walking pattern at period dt, from t = 1 s.
inline std::vector<SensorFrame> walking_frames(int n, double dt) {
  std::vector<SensorFrame> v;
  v.reserve(static_cast<std::size_t>(n));
  SensorFrame f;
  double theta = 0.0;
  const double stride_s = 1.1;
  for (int k = 0; k < n; ++k) {
    const double t = 1.0 + k * dt;
    const double phase = std::fmod(t, stride_s) / stride_s;  // 0 = resisted heel strike
    const bool r_on = phase < 0.6;
    const bool ur_on = phase < 0.1 || phase >= 0.5;
    if (k % 10 == 0) {  // 100 Hz radio
      f.switches = static_cast<std::uint16_t>((r_on ? 0x0031 : 0) | (ur_on ? 0x0C40 : 0));
      f.switches_stamp_s = t;
      ++f.radio_frames;
    }
    theta += 63.0 * (0.8 + 0.4 * std::sin(6.283185307 * phase)) * dt;
    f.t_s = t;
    f.encoder_counts = static_cast<std::int32_t>(theta * 4000 / 6.283185307179586);
    f.encoder_stamp_s = t;
    v.push_back(f);
  }
  return v;
}

/// Starts a trial at 56 N on the pattern's first frame.
inline void start_walking(core::Controller& c, const std::vector<SensorFrame>& frames, double dt) {
  core::OperatorCommand start;
  start.kind = core::CommandKind::kStart;
  start.seq = 1;
  start.force_N = 56.0;
  (void)c.step(frames[0], start, dt);
}

/// The step loop: while more() is true, hands the next frame of the pattern
/// to step(frame), which runs Controller::step (and whatever the caller
/// measures around it) and returns its ControlOutput. The pattern repeats
/// after its last frame with time, encoder counts and radio frame numbers
/// carried on, so the core sees one continuous walk. Nothing here allocates.
/// Returns the ticks spent resisting (Resisting or Resisting Timer).
template <typename More, typename Step>
long drive_walking(const std::vector<SensorFrame>& frames, double dt, More&& more, Step&& step) {
  long resisting = 0;
  double t_offset = 0.0;
  std::int32_t count_offset = 0;
  std::uint32_t frame_offset = 0;
  std::size_t k = 1;
  const SensorFrame& last = frames.back();
  while (more()) {
    SensorFrame f = frames[k];
    f.t_s += t_offset;
    f.switches_stamp_s += t_offset;
    f.encoder_stamp_s += t_offset;
    f.encoder_counts += count_offset;
    f.radio_frames += frame_offset;
    const core::ControlOutput& o = step(static_cast<const SensorFrame&>(f));
    resisting += (o.state == core::State::kResisting || o.state == core::State::kResistingTimer) ? 1 : 0;
    if (++k == frames.size()) {
      k = 0;
      t_offset += last.t_s - frames[0].t_s + dt;
      count_offset += last.encoder_counts;
      frame_offset += last.radio_frames;
    }
  }
  return resisting;
}

}  // namespace gpt::bench
