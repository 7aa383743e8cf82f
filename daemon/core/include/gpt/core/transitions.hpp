// gpt/core/transitions.hpp — the supervisor's transition table (GPT profile),
// written once: every state change Supervisor::step() can make (Fig. 3.6,
// §3.3.4, with the safety additions of DESIGN §9.4–§9.10), and the outputs
// each state may drive.
//
// Three things are held to this table (tests/unit/core):
//   * the C++ supervisor: every state change seen in ≥ 100 000 random input
//     sequences is a row here (from, to, TransitionReason), every row is seen,
//     and every Decision's brake/motor mode is allowed for its state;
//   * the Promela model daemon/core/model/supervisor.pml: its GO(from, to,
//     trigger) statements are exactly the rows here, and SPIN checks that
//     every move it makes is a row and every output is allowed
//     (promela_table() writes both as Promela macros);
//   * SPIN then proves on the model: Motor Error is absorbing; the brake is
//     never on in Idle or Reeling; the motor never reels outside Reeling and
//     Manual Reel; every Resisting episode ends; a Stop always reaches Idle.
// The force-display profile (Start → Resisting, §2.5) is not in the table.
#pragma once

#include <cstdint>
#include <string>

#include "gpt/core/supervisor.hpp"
#include "gpt/core/types.hpp"

namespace gpt::core {

/// What caused a state change (the model's names; one per guard of step()).
enum class Trigger : std::uint8_t {
  kRunaway,           ///< reel-direction motion nobody commanded (§3.3.4), from every state
  kNonFinite,         ///< a NaN/inf reached the outputs (Controller: on_non_finite)
  kTickGap,           ///< a period above supervisor.max_tick_gap_s (DESIGN §9.6)
  kDeviceFault,       ///< a device component stopped delivering
  kStart,
  kStop,
  kReel,
  kManualReelStart,
  kManualReelStop,
  kReleaseDone,       ///< the release a Stop or a device fault began has finished
  kGaitResist,        ///< Ron·URoff with the link up (Fig. 3.6)
  kGaitLost,          ///< Roff·URoff or the link lost (Fig. 3.6: Resisting Timer)
  kGaitRelease,       ///< Roff·URon: the resisted foot lifted (Fig. 3.6)
  kPatternFault,      ///< kFaultSwitchPattern (DESIGN §9.9)
  kSingleStanceBound, ///< DESIGN §9.7
  kDoubleSupportBound,
  kEpisodeBound,
  kTimerResist,       ///< Resisting Timer: a fresh frame with Ron
  kTimerRelease,      ///< Resisting Timer: a fresh frame with Roff·URon
  kTimerExpired,      ///< Resisting Timer: supervisor.resisting_timer_s passed
  kEncoderStale,
  kReelDone,          ///< θ back within reel_done_angle_rad
  kReelTimeout,
  kReelTension,       ///< DESIGN §9.10: load cell above reel_max_tension_N
  kReelPulled,        ///< DESIGN §9.10: the shaft unwinds against the reel
  kReelStall,         ///< DESIGN §9.10: the cable does not come in
  kFreePull,          ///< the cable pulls with the brake off (kFaultFreePull, docs/safety.md)
  kRecoil,            ///< the held cable pulls the person back (supervisor.recoil_*, docs/safety.md)
};
inline constexpr int kTriggerCount = 28;
/// "Runaway", "NonFinite", ... (the model's spelling).
const char* trigger_name(Trigger t) noexcept;

struct TransitionRow {
  State from;
  State to;
  Trigger trigger;
  std::uint32_t reason;  ///< TransitionReason carried by the kStateChanged event
};

namespace detail {
constexpr State I = State::kIdle, N = State::kNonResisting, R = State::kResisting, T = State::kResistingTimer,
                L = State::kReeling, M = State::kManualReel, E = State::kMotorError;
using Tr = Trigger;
}  // namespace detail

/// Every state change of the GPT profile. Within one `from` state the rows
/// of the automatic transitions are in the order step() tries them.
inline constexpr TransitionRow kTransitions[] = {
    // 1. Motor Error, from every state; nothing leaves it.
    {detail::I, detail::E, detail::Tr::kRunaway, kReasonNone},
    {detail::N, detail::E, detail::Tr::kRunaway, kReasonNone},
    {detail::R, detail::E, detail::Tr::kRunaway, kReasonNone},
    {detail::T, detail::E, detail::Tr::kRunaway, kReasonNone},
    {detail::L, detail::E, detail::Tr::kRunaway, kReasonNone},
    {detail::M, detail::E, detail::Tr::kRunaway, kReasonNone},
    // A non-finite value: outputs off, Idle.
    {detail::N, detail::I, detail::Tr::kNonFinite, kReasonNone},
    {detail::R, detail::I, detail::Tr::kNonFinite, kReasonNone},
    {detail::T, detail::I, detail::Tr::kNonFinite, kReasonNone},
    {detail::L, detail::I, detail::Tr::kNonFinite, kReasonNone},
    {detail::M, detail::I, detail::Tr::kNonFinite, kReasonNone},
    // 1b. The loop stalled: outputs off on this tick.
    {detail::N, detail::I, detail::Tr::kTickGap, kReasonNone},
    {detail::R, detail::I, detail::Tr::kTickGap, kReasonNone},
    {detail::T, detail::I, detail::Tr::kTickGap, kReasonNone},
    {detail::L, detail::I, detail::Tr::kTickGap, kReasonNone},
    {detail::M, detail::I, detail::Tr::kTickGap, kReasonNone},
    // A device is down: a brake that is on is released first (DESIGN §9.8).
    {detail::R, detail::N, detail::Tr::kDeviceFault, kReasonDeviceFault},
    {detail::T, detail::N, detail::Tr::kDeviceFault, kReasonDeviceFault},
    {detail::R, detail::I, detail::Tr::kDeviceFault, kReasonNone},  // brake.release_time_s = 0
    {detail::T, detail::I, detail::Tr::kDeviceFault, kReasonNone},
    {detail::N, detail::I, detail::Tr::kDeviceFault, kReasonNone},
    {detail::L, detail::I, detail::Tr::kDeviceFault, kReasonNone},
    {detail::M, detail::I, detail::Tr::kDeviceFault, kReasonNone},
    // 2. Operator commands (gpt/core/command_check.hpp).
    {detail::I, detail::N, detail::Tr::kStart, kReasonNone},
    {detail::I, detail::L, detail::Tr::kReel, kReasonNone},
    {detail::I, detail::M, detail::Tr::kManualReelStart, kReasonNone},
    {detail::M, detail::I, detail::Tr::kManualReelStop, kReasonNone},
    {detail::R, detail::N, detail::Tr::kStop, kReasonStopRelease},
    {detail::T, detail::N, detail::Tr::kStop, kReasonStopRelease},
    {detail::N, detail::I, detail::Tr::kStop, kReasonNone},
    {detail::R, detail::I, detail::Tr::kStop, kReasonNone},  // brake.release_time_s = 0 (the seed's Stop)
    {detail::T, detail::I, detail::Tr::kStop, kReasonNone},
    {detail::L, detail::I, detail::Tr::kStop, kReasonNone},
    {detail::M, detail::I, detail::Tr::kStop, kReasonNone},
    // 3. Automatic transitions, per state in the order step() tries them.
    {detail::N, detail::I, detail::Tr::kReleaseDone, kReasonReleaseDone},
    {detail::N, detail::I, detail::Tr::kFreePull, kReasonFreePull},
    {detail::N, detail::R, detail::Tr::kGaitResist, kReasonNone},
    {detail::R, detail::N, detail::Tr::kEpisodeBound, kReasonEpisodeBound},
    {detail::R, detail::T, detail::Tr::kGaitLost, kReasonNone},
    {detail::R, detail::N, detail::Tr::kGaitRelease, kReasonNone},
    {detail::R, detail::N, detail::Tr::kPatternFault, kReasonSwitchPattern},
    {detail::R, detail::N, detail::Tr::kSingleStanceBound, kReasonSingleStanceBound},
    {detail::R, detail::N, detail::Tr::kDoubleSupportBound, kReasonDoubleSupportBound},
    {detail::R, detail::N, detail::Tr::kRecoil, kReasonRecoil},
    {detail::T, detail::N, detail::Tr::kEpisodeBound, kReasonEpisodeBound},
    {detail::T, detail::N, detail::Tr::kPatternFault, kReasonSwitchPattern},
    {detail::T, detail::R, detail::Tr::kTimerResist, kReasonNone},
    {detail::T, detail::N, detail::Tr::kTimerRelease, kReasonNone},
    {detail::T, detail::N, detail::Tr::kTimerExpired, kReasonNone},
    {detail::L, detail::I, detail::Tr::kEncoderStale, kReasonNone},
    {detail::L, detail::I, detail::Tr::kReelDone, kReasonNone},
    {detail::L, detail::I, detail::Tr::kReelTimeout, kReasonNone},
    {detail::L, detail::I, detail::Tr::kReelTension, kReasonReelTension},
    {detail::L, detail::I, detail::Tr::kReelPulled, kReasonReelPulled},
    {detail::L, detail::I, detail::Tr::kReelStall, kReasonReelStall},
    {detail::M, detail::I, detail::Tr::kEncoderStale, kReasonNone},
    {detail::M, detail::I, detail::Tr::kReelTension, kReasonReelTension},
    {detail::M, detail::I, detail::Tr::kReelPulled, kReasonReelPulled},
};

/// What a state may drive (Supervisor's Decision), as bit masks of
/// 1 << BrakeMode and 1 << MotorMode.
struct StateOutputs {
  State state;
  std::uint8_t brake_modes;
  std::uint8_t motor_modes;
};

constexpr std::uint8_t bit(BrakeMode b) { return static_cast<std::uint8_t>(1u << static_cast<unsigned>(b)); }
constexpr std::uint8_t bit(MotorMode m) { return static_cast<std::uint8_t>(1u << static_cast<unsigned>(m)); }

inline constexpr StateOutputs kStateOutputs[] = {
    {State::kIdle, bit(BrakeMode::kOff), bit(MotorMode::kOff)},
    // the brake is off, or a release runs (Stop, a fault, a bound, the Resisting Timer's end)
    {State::kNonResisting, static_cast<std::uint8_t>(bit(BrakeMode::kOff) | bit(BrakeMode::kRelease)),
     static_cast<std::uint8_t>(bit(MotorMode::kOff) | bit(MotorMode::kFrictionComp))},
    {State::kResisting, bit(BrakeMode::kResist),
     static_cast<std::uint8_t>(bit(MotorMode::kOff) | bit(MotorMode::kFrictionComp))},
    {State::kResistingTimer, bit(BrakeMode::kResist),
     static_cast<std::uint8_t>(bit(MotorMode::kOff) | bit(MotorMode::kFrictionComp))},
    {State::kReeling, bit(BrakeMode::kOff), bit(MotorMode::kReel)},
    {State::kManualReel, bit(BrakeMode::kOff), bit(MotorMode::kReel)},
    {State::kMotorError, bit(BrakeMode::kLock), bit(MotorMode::kOff)},
};

/// Is (from, to, reason) a row of kTransitions?
bool is_transition(State from, State to, std::uint32_t reason) noexcept;
/// Does the table allow this output in this state?
bool output_allowed(State s, BrakeMode b, MotorMode m) noexcept;

/// The model's spelling of a state: IDLE, NONRES, RES, RT, REEL, MREEL, MERR.
const char* promela_state_name(State s) noexcept;

/// The table as Promela macros for daemon/core/model/supervisor.pml:
/// IS_ROW(f, t, g) and OUT_OK(s, b, m) (setup / test time; allocates).
std::string promela_table();

}  // namespace gpt::core
