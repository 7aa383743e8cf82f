// Words for a telemetry sample; see gpt/runtime/telemetry.hpp.
#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

const char* trial_end_reason(const TelemetrySample& s) noexcept {
  if ((s.flags & kSampleShutdown) != 0) return "shutdown";
  if ((s.flags & kSampleFinal) != 0) return "end-of-run";
  if ((s.flags & kSampleTrialEnd) == 0) return "recorder-end";
  switch (s.trial_end) {
    case TrialEnd::kCalibrationDone: return "calibration-done";
    case TrialEnd::kForceLimit: return "force-limit";
    case TrialEnd::kFault: return "fault";
    case TrialEnd::kStop:
    case TrialEnd::kNone: break;  // kNone: a sample made without a Session (tests, tools) closing a trial
  }
  return "stop";
}

}  // namespace gpt::runtime
