// Synthetic gait truth for the sensor-model tests: a metronome walker.
#pragma once

#include <cmath>

#include "gpt/plant/sensors.hpp"

namespace gpt::plant::test {

/// Resisted stance k on [t0 + k·stride, + stance); unresisted half a stride later.
struct SynthGait {
  double t0_s = 0.5;
  double stride_s = 1.0;
  double stance_s = 0.6;

  static void leg(double t, double first_on, double stride, double stance, bool& contact, double& on, double& off) {
    const double k = std::floor((t - first_on) / stride);
    if (k < 0) {
      contact = false;
      on = off = -1.0;
      return;
    }
    on = first_on + k * stride;
    off = on + stance;
    contact = t < off;
  }

  TruthSample at(double t) const {
    TruthSample s;
    s.t_s = t;
    leg(t, t0_s, stride_s, stance_s, s.r_contact, s.r_stance_on_s, s.r_stance_off_s);
    leg(t, t0_s + 0.5 * stride_s, stride_s, stance_s, s.ur_contact, s.ur_stance_on_s, s.ur_stance_off_s);
    return s;
  }
};

}  // namespace gpt::plant::test
