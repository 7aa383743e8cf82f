// calibration.cpp — the §2.3.1 current schedule; see gpt/core/calibration.hpp.
#include "gpt/core/calibration.hpp"

#include <cmath>

namespace gpt::core {

int calibration_level_count(const CalibrationParams& c) noexcept { return c.steps > 0 ? 2 * c.steps - 1 : 0; }

double calibration_duration_s(const CalibrationParams& c) noexcept {
  return static_cast<double>(calibration_level_count(c)) * c.dwell_s;
}

// [control thread]
int calibration_level(const CalibrationParams& c, double since_start_s) noexcept {
  const int n = calibration_level_count(c);
  if (n == 0 || !(c.dwell_s > 0.0) || !(since_start_s >= 0.0) || !std::isfinite(since_start_s)) return -1;
  // A level change lands on the first tick at or after its boundary; 1 ns
  // absorbs the rounding of a sum of periods.
  const double k = std::floor((since_start_s + 1e-9) / c.dwell_s);
  return k < static_cast<double>(n) ? static_cast<int>(k) : -1;
}

// [control thread]
double calibration_level_current_A(const CalibrationParams& c, int level) noexcept {
  const int n = calibration_level_count(c);
  if (level < 0 || level >= n) return 0.0;
  const int k = level < c.steps ? level : 2 * (c.steps - 1) - level;  // rising, then falling
  if (c.steps == 1) return c.start_current_A;
  return c.start_current_A + (c.max_current_A - c.start_current_A) * static_cast<double>(k) /
                                 static_cast<double>(c.steps - 1);
}

// [control thread]
double calibration_current_A(const CalibrationParams& c, double since_start_s) noexcept {
  return calibration_level_current_A(c, calibration_level(c, since_start_s));
}

}  // namespace gpt::core
