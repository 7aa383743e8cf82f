// Fuzz target: the DDS command check. Bytes become the daemon's state and
// profile and a series of gpt_dds::Command samples from a few sources; each
// goes through the console's pre-check (precheck_command) and the bridge's
// CommandValidator, whose verdict rests on the core's check_command. Any
// input must end in a verdict; a crash, undefined behaviour, or one of these
// broken promises is a finding:
//  * a command the validator lets through has finite numbers and passes the
//    core's own check in that state and the console's pre-check;
//  * the same (source, sender, seq) a second time is a duplicate;
//  * Stop and ManualReelStop are never rate limited.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "gpt/core/command_check.hpp"
#include "gpt/core/params.hpp"
#include "gpt/dds/bridge.hpp"
#include "gpt/dds/names.hpp"
#include "gpt/dds/qos.hpp"  // gpt_dds_Command (generated from idl/gpt.idl)

namespace {

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  std::uint8_t byte() noexcept {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  bool take(void* dst, std::size_t k) noexcept {
    if (n < k) return false;
    std::memcpy(dst, p, k);
    p += k;
    n -= k;
    return true;
  }
};

bool finite_fields(const gpt_dds_Command& c) {
  return std::isfinite(c.force_N) && std::isfinite(c.value) && std::isfinite(c.stiffness_N_m) &&
         std::isfinite(c.damping_Ns_m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  const std::uint8_t head = in.byte();
  const auto state = static_cast<gpt::core::State>(head % gpt::core::kStateCount);
  const bool display = (head & 0x80) != 0;
  gpt::core::Params params = display ? gpt::core::force_display_defaults() : gpt::core::Params{};
  gpt_dds_Status status{};
  std::snprintf(status.device_profile, sizeof status.device_profile, "%s", display ? "force_display" : "gpt");
  status.max_force_N = params.supervisor.max_force_N;
  status.control_rate_Hz = params.control_rate_Hz;

  gpt::dds::CommandValidator v(params);
  double now_s = 0.0;
  for (int i = 0; i < 64; ++i) {
    const std::uint8_t ctl = in.byte();
    gpt_dds_Command c{};
    if (!in.take(&c, sizeof c)) break;
    const std::uint64_t source = ctl & 0x3;    // a few participants
    now_s += (ctl >> 2) * 0.001;              // time moves on by 0..63 ms
    const bool judge = (ctl & 0x40) == 0;
    (void)gpt::dds::precheck_command(c, nullptr);
    const gpt::dds::Reason pre = gpt::dds::precheck_command(c, &status);
    const gpt::dds::Reason r = v.check(c, state, source, now_s, judge);
    const bool stop = c.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kStop) ||
                      c.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kManualReelStop);
    if (stop && r == gpt::dds::Reason::kRateLimited) std::abort();
    if (r != gpt::dds::Reason::kNone) continue;
    if (!finite_fields(c) && !(c.kind == static_cast<std::uint8_t>(gpt::core::CommandKind::kSetParam) &&
                               c.param == gpt::dds::kParamTelemetryRate_Hz))
      std::abort();
    if (pre != gpt::dds::Reason::kNone) std::abort();  // the console would not have sent what the daemon takes
    if (judge && v.check_fields(c, state) != gpt::dds::Reason::kNone) std::abort();
    if (v.check(c, state, source, now_s, judge) != gpt::dds::Reason::kDuplicateSeq) std::abort();
  }
  return 0;
}
