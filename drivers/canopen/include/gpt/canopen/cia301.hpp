// gpt/canopen/cia301.hpp — the CANopen application layer subset gptd uses
// (CiA 301 v4.2): pure encoders and decoders of NMT, SYNC, heartbeat, EMCY,
// expedited SDO and PDO mapping entries. No I/O, no allocation.
//
// Pre-defined connection set (CiA 301 §7.3.5), node id n = 1..127:
//   NMT 0x000 · SYNC 0x080 · EMCY 0x080+n · TPDO1..4 0x180/0x280/0x380/0x480+n
//   RPDO1..4 0x200/0x300/0x400/0x500+n · SDO server→client 0x580+n,
//   client→server 0x600+n · heartbeat (NMT error control) 0x700+n.
// Every multi-byte value on the bus is little-endian (CiA 301 §7.1.2).
#pragma once

#include <cstdint>
#include <optional>

#include "gpt/canopen/frame.hpp"

namespace gpt::canopen {

inline constexpr std::uint32_t kCobNmt = 0x000;
inline constexpr std::uint32_t kCobSync = 0x080;
inline constexpr std::uint32_t kCobEmcy = 0x080;
inline constexpr std::uint32_t kCobTpdo1 = 0x180;
inline constexpr std::uint32_t kCobRpdo1 = 0x200;
inline constexpr std::uint32_t kCobTpdo2 = 0x280;
inline constexpr std::uint32_t kCobRpdo2 = 0x300;
inline constexpr std::uint32_t kCobSdoTx = 0x580;  ///< server → client (responses)
inline constexpr std::uint32_t kCobSdoRx = 0x600;  ///< client → server (requests)
inline constexpr std::uint32_t kCobHeartbeat = 0x700;

constexpr bool valid_node(int node) noexcept { return node >= 1 && node <= 127; }

// ------------------------------------------------------------------ NMT
/// NMT command specifiers (CiA 301 §7.2.8.3.1).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
/// NMT states as reported in the heartbeat (CiA 301 §7.2.8.3.2.1).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
const char* to_string(NmtState s) noexcept;

/// NMT node control to `node` (0 = all nodes).
CanFrame nmt(NmtCommand cs, std::uint8_t node) noexcept;
struct NmtMessage {
  NmtCommand command;
  std::uint8_t node;
};
std::optional<NmtMessage> decode_nmt(const CanFrame& f) noexcept;

// ----------------------------------------------------------- SYNC, heartbeat
/// SYNC without a counter (CiA 301 §7.2.5): id 0x080, DLC 0.
CanFrame sync_frame() noexcept;
bool is_sync(const CanFrame& f) noexcept;

CanFrame heartbeat(std::uint8_t node, NmtState s) noexcept;
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
/// A heartbeat or boot-up message (id 0x701..0x77F, DLC 1, a known state;
/// the toggle bit of node guarding is masked off).
std::optional<Heartbeat> decode_heartbeat(const CanFrame& f) noexcept;

// ------------------------------------------------------------------ EMCY
/// An emergency object (CiA 301 §7.2.7): error code (u16), error register
/// (object 0x1001), five manufacturer-specific bytes.
struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t vendor[5]{};
};
CanFrame emcy(const Emcy& e) noexcept;
/// id 0x081..0x0FF with DLC 8.
std::optional<Emcy> decode_emcy(const CanFrame& f) noexcept;
/// Text of an EMCY error code (CiA 301 Table 26 classes, CiA 402 drive
/// codes where gptd knows them): never null.
const char* emcy_text(std::uint16_t code) noexcept;

// ------------------------------------------------------------------ SDO
/// SDO abort codes (CiA 301 §7.2.4.3.17, Table 22).
enum SdoAbort : std::uint32_t {
  kAbortToggle = 0x05030000,
  kAbortTimeout = 0x05040000,
  kAbortCommand = 0x05040001,
  kAbortUnsupportedAccess = 0x06010000,
  kAbortWriteOnly = 0x06010001,
  kAbortReadOnly = 0x06010002,
  kAbortNoObject = 0x06020000,
  kAbortNotMappable = 0x06040041,
  kAbortPdoLength = 0x06040042,
  kAbortParamIncompatible = 0x06040043,
  kAbortLength = 0x06070010,
  kAbortLengthHigh = 0x06070012,
  kAbortLengthLow = 0x06070013,
  kAbortNoSubindex = 0x06090011,
  kAbortRange = 0x06090030,
  kAbortRangeHigh = 0x06090031,
  kAbortRangeLow = 0x06090032,
  kAbortGeneral = 0x08000000,
  kAbortTransfer = 0x08000020,
  kAbortLocalControl = 0x08000021,
  kAbortDeviceState = 0x08000022,
};
/// Text of an abort code (never null; "unknown abort code" otherwise).
const char* sdo_abort_text(std::uint32_t code) noexcept;

/// Expedited initiate-download request (client → 0x600+node): `size` 1..4
/// bytes of `value` (CiA 301 §7.2.4.3.3, ccs = 1, e = 1, s = 1).
CanFrame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size) noexcept;
/// Initiate-upload request (client → 0x600+node, ccs = 2).
CanFrame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;
/// Abort transfer (either direction; `to_server` picks 0x600+ or 0x580+).
CanFrame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                   bool to_server) noexcept;
/// Server responses (server → 0x580+node).
CanFrame sdo_download_ok(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;
CanFrame sdo_upload_ok(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                       std::uint8_t size) noexcept;

enum class SdoKind : std::uint8_t {
  kDownloadRequest,   ///< client asks to write (expedited)
  kUploadRequest,     ///< client asks to read
  kDownloadResponse,  ///< server confirms a write
  kUploadResponse,    ///< server answers a read (expedited)
  kAbort,
  kUnsupported,       ///< valid SDO id, but a segmented/block transfer or a bad specifier
};
struct SdoMessage {
  SdoKind kind = SdoKind::kUnsupported;
  std::uint8_t node = 0;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  ///< data (download request, upload response) or abort code
  std::uint8_t size = 0;    ///< 1..4 data bytes; 0 when the size was not indicated
};
/// A frame on 0x581..0x5FF (responses, aborts from the server) or
/// 0x601..0x67F (requests, aborts from the client) with DLC 8.
std::optional<SdoMessage> decode_sdo(const CanFrame& f) noexcept;

// ------------------------------------------------------------------ PDO
/// One mapping entry of 0x1600.. / 0x1A00.. (CiA 301 §7.5.2.36): index,
/// sub-index and length in bits.
constexpr std::uint32_t pdo_map(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
/// COB-ID entry bit 31: the PDO does not exist / is not valid (§7.5.2.35).
inline constexpr std::uint32_t kPdoInvalid = 0x80000000u;

// Little-endian helpers on a frame's data.
constexpr std::uint32_t get_le(const CanFrame& f, std::size_t at, std::size_t n) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n && at + i < 8; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}
constexpr void put_le(CanFrame& f, std::size_t at, std::size_t n, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < n && at + i < 8; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace gpt::canopen
