// The C++ supervisor against its transition table (gpt/core/transitions.hpp)
// on 100 000 random input sequences (rapidcheck; label fuzz): every state
// change is a row of the table, every row is seen, every Decision is an
// output the table allows, Motor Error is absorbing, no Resisting episode
// outlasts its bound, the brake is never on in Idle or the reels and the
// motor reels only there. The SPIN model is held to the same table by
// test_model.cpp.
//
// Each tick is one random 32-bit word (shrinking drives words to 0, a quiet
// tick: both feet down, link up, no command, no fault). The periods are
// 10 ms and the time bounds short (kParams) so that every bound is reached
// within a sequence of up to 60 words (a word holds for 1 to 15 ticks).
#include <gtest/gtest.h>
#include <rapidcheck.h>

#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>
#include <tuple>
#include <vector>

#include "gpt/core/event_sink.hpp"
#include "gpt/core/supervisor.hpp"
#include "gpt/core/transitions.hpp"

namespace gpt::core {
namespace {

constexpr int kSequences = 100000;
constexpr int kMaxWords = 60;
constexpr std::uint64_t kSeed = 0x7370696e32ull;
constexpr double kDt_s = 0.01;

/// Shipped behaviour with short time bounds (seed_behaviour = false), or the
/// seed's Fig. 3.6 (Stop and faults drop the brake at once, no stance bounds).
Params test_params(bool seed_behaviour) {
  Params p = seed_behaviour ? seed_behaviour_params() : Params{};
  SupervisorParams& s = p.supervisor;
  s.resisting_timer_s = 0.03;
  s.motor_error_window_s = 0.02;
  s.reel_timeout_s = 0.5;
  s.max_tick_gap_s = 0.05;
  if (!seed_behaviour) {
    s.single_stance_cap_s = 0.12;
    s.double_support_min_s = 0.03;
    s.double_support_cap_s = 0.08;
    p.brake.release_time_s = 0.03;
  }
  s.tether_window_s = 0.02;
  s.reel_stall_s = 0.04;
  s.reel_coast_s = 0.02;
  s.free_pull_settle_s = 0.02;
  s.free_pull_window_s = 0.02;
  p.brake.ramp_time_s = 0.02;
  return p;
}

using Seen = std::tuple<int, int, std::uint32_t>;
std::set<Seen> g_seen;  // (from, to, reason) over the whole run
long g_ticks = 0;

struct Sink : EventSink {
  explicit Sink(ControlOutput& o) : EventSink(o) {}
};

/// One tick's inputs from one random word.
struct Tick {
  SupervisorInput in;
  OperatorCommand cmd;
  bool non_finite = false;
};

Tick decode(std::uint32_t w, int rep, double t, double& stamp, std::uint32_t& seq) {  // bits 30..31: see run_sequence
  Tick k;
  SupervisorInput& in = k.in;
  in.t_s = t;
  in.dt_s = kDt_s;
  const unsigned gait = w & 3u;  // 0: both down (quiet), 1: Ron·URoff, 2: Roff·URon, 3: none
  in.gait.r_on = gait == 0 || gait == 1;
  in.gait.ur_on = gait == 0 || gait == 2;
  in.gait.link_ok = ((w >> 2) & 7u) != 7u;
  in.gait.pattern_fault = ((w >> 5) & 15u) == 15u;
  if (in.gait.link_ok && ((w >> 9) & 1u) == 0u) stamp = t;  // a fresh radio frame
  in.radio_stamp_s = stamp;
  const unsigned c = (w >> 10) & 31u;  // 1..6: a command
  static constexpr CommandKind kCmds[] = {CommandKind::kStart, CommandKind::kStop, CommandKind::kReel,
                                          CommandKind::kManualReelStart, CommandKind::kManualReelStop,
                                          CommandKind::kSetParam};
  if (c >= 1 && c <= 6) {
    k.cmd.kind = kCmds[c - 1];
    k.cmd.seq = ++seq;
    k.cmd.force_N = ((w >> 15) & 1u) ? 5.0 : 56.0;
    k.cmd.param = ParamId::kForce_N;
    k.cmd.value = 40.0;
  }
  const unsigned fault = (w >> 16) & 63u;  // rare faults
  k.non_finite = fault == 1;
  in.tick_gap = fault == 2;
  if (in.tick_gap) in.dt_s = 0.2;
  in.device_fault = fault == 3 || fault == 4;
  in.encoder_stale = fault == 5;
  // shaft: 0 still (quiet), 1 unwinding as in walking, 2 reeling in, 3 reel-direction runaway, 4 pulled out
  static constexpr double kOmega[] = {0.0, 2.0, -25.0, -90.0, 6.0, 0.0, 1.0, -25.0};
  in.omega_rad_s = kOmega[(w >> 22) & 7u];
  in.theta_raw_rad = ((w >> 25) & 3u) == 3u ? 0.0 : 20.0;  // 0: the cable is in
  in.tension_fresh = ((w >> 27) & 1u) != 0;
  // 12 N: above the reel bounds; 30 N: a pull with the brake off
  // (free_pull_N), falling 2 N a tick while the word holds (a held cable
  // giving way: supervisor.recoil_drop_N)
  static constexpr double kTension_N[] = {0.5, 0.5, 30.0, 12.0};
  const unsigned lc = (w >> 28) & 3u;
  in.tension_N = kTension_N[lc] - (lc == 2u ? 2.0 * rep : 0.0);
  return k;
}

void run_sequence(Supervisor& sup, const Params& p, const std::vector<std::uint32_t>& words) {
  sup.reset();
  ControlOutput out{};
  double stamp = -1.0;
  std::uint32_t seq = 0;
  bool was_error = false;
  int resisting_ticks = 0;
  // The whole episode: single_stance_cap_s + double_support_cap_s, one tick of
  // rounding; the seed's caps are an hour.
  const double cap_s = p.supervisor.single_stance_cap_s + p.supervisor.double_support_cap_s;
  const int cap_ticks = static_cast<int>(cap_s / kDt_s + 1e-9) + 1;
  // A word holds for 1, 2, 6 or 15 ticks (its top two bits), so phases last
  // long enough to reach the bounds; its command only on the first of them.
  static constexpr int kRepeat[] = {1, 2, 6, 15};
  long tick = 0;
  for (std::size_t i = 0; i < words.size(); ++i)
  for (int rep = 0; rep < kRepeat[words[i] >> 30]; ++rep) {
    const double t = static_cast<double>(++tick) * kDt_s;
    Tick k = decode(words[i], rep, t, stamp, seq);
    if (rep > 0) k.cmd = OperatorCommand{};
    out.n_events = 0;
    Sink ev(out);
    const State before = sup.state();
    Decision d{};
    if (k.non_finite) {
      // as the Controller does on a non-finite frame: reject, then Idle
      sup.reject(k.cmd, before == State::kMotorError ? RejectReason::kMotorErrorLatched : RejectReason::kNotFinite, t, ev);
      sup.on_non_finite(t, ev);
      d.state = sup.state();
      d.brake = d.state == State::kMotorError ? BrakeMode::kLock : BrakeMode::kOff;
    } else {
      d = sup.step(k.in, k.cmd, ev);
    }
    ++g_ticks;
    State cur = before;
    for (int e = 0; e < out.n_events; ++e) {
      const Event& x = out.events[e];
      if (x.kind != EventKind::kStateChanged) continue;
      const State from = static_cast<State>(x.a), to = static_cast<State>(x.b);
      RC_ASSERT(from == cur);
      RC_ASSERT(is_transition(from, to, x.bits));
      g_seen.emplace(x.a, x.b, x.bits);
      cur = to;
    }
    RC_ASSERT(cur == sup.state());
    RC_ASSERT(d.state == sup.state());
    RC_ASSERT(output_allowed(d.state, d.brake, d.motor));
    if (d.state == State::kIdle || d.state == State::kReeling || d.state == State::kManualReel)
      RC_ASSERT(d.brake == BrakeMode::kOff);
    if (d.motor == MotorMode::kReel) RC_ASSERT(d.state == State::kReeling || d.state == State::kManualReel);
    if (was_error) RC_ASSERT(d.state == State::kMotorError);
    was_error = d.state == State::kMotorError;
    const bool resisting = d.state == State::kResisting || d.state == State::kResistingTimer;
    resisting_ticks = resisting ? resisting_ticks + 1 : 0;
    RC_ASSERT(resisting_ticks <= cap_ticks);
  }
}

TEST(SupervisorRandom, FollowsTheTransitionTable) {
  Supervisor shipped(test_params(false));
  Supervisor seed(test_params(true));
  const Params p_shipped = test_params(false), p_seed = test_params(true);
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  rc::detail::TestMetadata md;
  md.id = std::string(info->test_suite_name()) + "/" + info->name();
  md.description = info->name();
  rc::detail::TestParams params = rc::detail::configuration().testParams;
  params.maxSuccess = kSequences;
  params.maxSize = kMaxWords;
  params.seed = kSeed;
  const auto result = rc::detail::checkTestable(
      [&] {
        const bool use_seed = *rc::gen::inRange(0, 4) == 0;
        const auto words =
            *rc::gen::container<std::vector<std::uint32_t>>(rc::gen::resize(100, rc::gen::inRange<std::uint32_t>(0u, 0xFFFFFFFFu)));
        if (use_seed) {
          run_sequence(seed, p_seed, words);
        } else {
          run_sequence(shipped, p_shipped, words);
        }
      },
      md, params);
  if (!result.is<rc::detail::SuccessResult>()) {
    std::ostringstream ss;
    rc::detail::printResultMessage(result, ss);
    FAIL() << ss.str();
  }
  EXPECT_EQ(result.get<rc::detail::SuccessResult>().numSuccess, kSequences);
  std::printf("[random] %d sequences, %ld ticks, %zu distinct (from, to, reason) seen\n", kSequences, g_ticks,
              g_seen.size());
  // Every row of the table happens: the table lists nothing the code cannot do.
  for (const TransitionRow& r : kTransitions) {
    EXPECT_TRUE(g_seen.count(Seen{static_cast<int>(r.from), static_cast<int>(r.to), r.reason}))
        << "never seen: " << to_string(r.from) << " -> " << to_string(r.to) << " (" << trigger_name(r.trigger) << ", "
        << transition_reason_name(r.reason) << ")";
  }
}

}  // namespace
}  // namespace gpt::core
