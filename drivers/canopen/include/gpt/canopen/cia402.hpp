// gpt/canopen/cia402.hpp — the CiA 402 drive profile subset gptd uses:
// objects, the power drive system state machine (CiA 402-2 §8.1.3,
// Fig. 4 "state machine"), statusword decoding, controlword commands, and
// cyclic synchronous torque mode. Pure functions, no I/O.
#pragma once

#include <cstdint>

namespace gpt::canopen::cia402 {

// Objects (CiA 402-2 §8.4 / §8.5 and CiA 301 communication objects).
inline constexpr std::uint16_t kDeviceType = 0x1000;         ///< u32; low 16 bits 0x0192 (= 402) for a drive
inline constexpr std::uint16_t kErrorRegister = 0x1001;      ///< u8
inline constexpr std::uint16_t kHeartbeatProducer = 0x1017;  ///< u16, ms
inline constexpr std::uint16_t kRpdo1Comm = 0x1400;          ///< :01 COB-ID, :02 transmission type, :05 event timer (deadline, ms)
inline constexpr std::uint16_t kRpdo1Map = 0x1600;
inline constexpr std::uint16_t kTpdo1Comm = 0x1800;          ///< :01 COB-ID, :02 transmission type
inline constexpr std::uint16_t kTpdo2Comm = 0x1801;
inline constexpr std::uint16_t kTpdo1Map = 0x1A00;
inline constexpr std::uint16_t kTpdo2Map = 0x1A01;
inline constexpr std::uint16_t kControlword = 0x6040;        ///< u16
inline constexpr std::uint16_t kStatusword = 0x6041;         ///< u16
inline constexpr std::uint16_t kModesOfOperation = 0x6060;   ///< i8
inline constexpr std::uint16_t kModesDisplay = 0x6061;       ///< i8
inline constexpr std::uint16_t kPositionActual = 0x6064;     ///< i32, increments
inline constexpr std::uint16_t kVelocityActual = 0x606C;     ///< i32, increments/s
inline constexpr std::uint16_t kTargetTorque = 0x6071;       ///< i16, per mille of rated torque
inline constexpr std::uint16_t kMaxTorque = 0x6072;          ///< u16, per mille of rated torque
inline constexpr std::uint16_t kTorqueActual = 0x6077;       ///< i16, per mille of rated torque
inline constexpr std::uint16_t kRatedCurrent = 0x6075;       ///< u32, mA
inline constexpr std::uint16_t kRatedTorque = 0x6076;        ///< u32, mN·m

inline constexpr std::uint16_t kDeviceProfile402 = 0x0192;
/// 0x6060 value for cyclic synchronous torque mode (CiA 402-2 §8.4.1).
inline constexpr std::int8_t kModeCyclicSyncTorque = 10;

/// The states of the power drive system (CiA 402-2 Fig. 4).
enum class State : std::uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled = 1,
  kReadyToSwitchOn = 2,
  kSwitchedOn = 3,
  kOperationEnabled = 4,
  kQuickStopActive = 5,
  kFaultReactionActive = 6,
  kFault = 7,
};
const char* to_string(State s) noexcept;

// Statusword bits (CiA 402-2 §8.4.2 Table 30).
inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kSwOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kSwFault = 1u << 3;
inline constexpr std::uint16_t kSwVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kSwQuickStop = 1u << 5;  ///< 0 = quick stop active
inline constexpr std::uint16_t kSwSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kSwWarning = 1u << 7;
inline constexpr std::uint16_t kSwRemote = 1u << 9;

/// The state a statusword reports (CiA 402-2 Table 30: masks 0x4F / 0x6F).
State decode_statusword(std::uint16_t sw) noexcept;
/// The statusword's state bits for `s` (bits 0..3, 5, 6; the rest 0).
std::uint16_t statusword_bits(State s) noexcept;

// Controlword commands (CiA 402-2 §8.4.1 Table 29; bit 0 switch on, 1
// enable voltage, 2 quick stop (0 = active), 3 enable operation, 7 fault reset).
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwDisableOperation = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;

enum class Command : std::uint8_t {
  kNone,
  kShutdown,
  kSwitchOn,
  kEnableOperation,   ///< also "switch on + enable operation" (transitions 3+4)
  kDisableOperation,  ///< same bits as kSwitchOn; meaning depends on the state
  kDisableVoltage,
  kQuickStop,
};
/// The command a controlword carries (Table 29), fault reset aside.
Command decode_controlword(std::uint16_t cw) noexcept;

/// The drive side of the state machine: the next state from `s` under
/// controlword `cw`, `prev_cw` being the previous one (fault reset acts on a
/// rising edge of bit 7, transition 15). Faults (transition 13) and the
/// automatic transitions 0, 1, 14 are the caller's.
State next_state(State s, std::uint16_t cw, std::uint16_t prev_cw) noexcept;

/// The master side: the controlword that moves a drive in state `s` one
/// step toward Operation enabled (`enable`), or toward Switched on with the
/// power stage idle (`!enable`). In Fault it asks for a reset when
/// `reset_faults`, alternating bit 7 with `prev_cw` so every reset is an edge.
std::uint16_t controlword_toward(State s, bool enable, bool reset_faults, std::uint16_t prev_cw) noexcept;

}  // namespace gpt::canopen::cia402
