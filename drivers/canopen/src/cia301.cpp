// CiA 301 codecs; see gpt/canopen/cia301.hpp.
#include "gpt/canopen/cia301.hpp"

namespace gpt::canopen {

namespace {
CanFrame make(std::uint32_t id, std::uint8_t dlc) noexcept {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  return f;
}
bool plain(const CanFrame& f) noexcept { return !f.extended && !f.remote && valid(f); }
}  // namespace

const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

CanFrame nmt(NmtCommand cs, std::uint8_t node) noexcept {
  CanFrame f = make(kCobNmt, 2);
  f.data[0] = static_cast<std::uint8_t>(cs);
  f.data[1] = node;
  return f;
}

std::optional<NmtMessage> decode_nmt(const CanFrame& f) noexcept {
  if (!plain(f) || f.id != kCobNmt || f.dlc != 2) return std::nullopt;
  switch (f.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82:
      if (f.data[1] > 127) return std::nullopt;
      return NmtMessage{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default: return std::nullopt;
  }
}

CanFrame sync_frame() noexcept { return make(kCobSync, 0); }
bool is_sync(const CanFrame& f) noexcept { return plain(f) && f.id == kCobSync && f.dlc <= 1; }

CanFrame heartbeat(std::uint8_t node, NmtState s) noexcept {
  CanFrame f = make(kCobHeartbeat + node, 1);
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const CanFrame& f) noexcept {
  if (!plain(f) || f.id <= kCobHeartbeat || f.id > kCobHeartbeat + 127 || f.dlc != 1) return std::nullopt;
  const std::uint8_t s = f.data[0] & 0x7F;
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F:
      return Heartbeat{static_cast<std::uint8_t>(f.id - kCobHeartbeat), static_cast<NmtState>(s)};
    default: return std::nullopt;
  }
}

CanFrame emcy(const Emcy& e) noexcept {
  CanFrame f = make(kCobEmcy + e.node, 8);
  put_le(f, 0, 2, e.code);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i) f.data[3 + i] = e.vendor[i];
  return f;
}

std::optional<Emcy> decode_emcy(const CanFrame& f) noexcept {
  if (!plain(f) || f.id <= kCobEmcy || f.id > kCobEmcy + 127 || f.dlc != 8) return std::nullopt;
  Emcy e;
  e.node = static_cast<std::uint8_t>(f.id - kCobEmcy);
  e.code = static_cast<std::uint16_t>(get_le(f, 0, 2));
  e.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) e.vendor[i] = f.data[3 + i];
  return e;
}

const char* emcy_text(std::uint16_t code) noexcept {
  // Exact codes first (CiA 301 Table 21; CiA 402 Annex for drives).
  switch (code) {
    case 0x0000: return "error reset or no error";
    case 0x2310: return "continuous over-current";
    case 0x2320: return "short circuit or earth leakage";
    case 0x3210: return "DC link over-voltage";
    case 0x3220: return "DC link under-voltage";
    case 0x4210: return "excess device temperature";
    case 0x7305: return "incremental sensor 1 fault";
    case 0x8110: return "CAN overrun (objects lost)";
    case 0x8120: return "CAN in error passive mode";
    case 0x8130: return "life guard or heartbeat error";
    case 0x8140: return "recovered from bus off";
    case 0x8150: return "CAN-ID collision";
    case 0x8210: return "PDO not processed due to length error";
    case 0x8220: return "PDO length exceeded";
    case 0x8240: return "unexpected SYNC data length";
    case 0x8250: return "RPDO timeout";
    case 0x8611: return "following error";
    default: break;
  }
  // Then the error class (high byte, then high nibble).
  switch (code & 0xFF00) {
    case 0x1000: return "generic error";
    case 0x2100: return "current, device input side";
    case 0x2200: return "current inside the device";
    case 0x2300: return "current, device output side";
    case 0x3100: return "mains voltage";
    case 0x3200: return "voltage inside the device";
    case 0x3300: return "output voltage";
    case 0x4100: return "ambient temperature";
    case 0x4200: return "device temperature";
    case 0x5000: return "device hardware";
    case 0x6100: return "internal software";
    case 0x6200: return "user software";
    case 0x6300: return "data set";
    case 0x7000: return "additional modules";
    case 0x8100: return "communication";
    case 0x8200: return "protocol error";
    case 0x8400: return "velocity or speed controller";
    case 0x8600: return "positioning controller";
    case 0x9000: return "external error";
    case 0xF000: return "additional functions";
    case 0xFF00: return "device specific";
    default: break;
  }
  switch (code & 0xF000) {
    case 0x2000: return "current";
    case 0x3000: return "voltage";
    case 0x4000: return "temperature";
    case 0x5000: return "device hardware";
    case 0x6000: return "device software";
    case 0x7000: return "additional modules";
    case 0x8000: return "monitoring";
    default: return "unknown error code";
  }
}

const char* sdo_abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case kAbortToggle: return "toggle bit not alternated";
    case kAbortTimeout: return "SDO protocol timed out";
    case kAbortCommand: return "client/server command specifier not valid or unknown";
    case kAbortUnsupportedAccess: return "unsupported access to an object";
    case kAbortWriteOnly: return "attempt to read a write only object";
    case kAbortReadOnly: return "attempt to write a read only object";
    case kAbortNoObject: return "object does not exist in the object dictionary";
    case kAbortNotMappable: return "object cannot be mapped to the PDO";
    case kAbortPdoLength: return "number and length of mapped objects would exceed PDO length";
    case kAbortParamIncompatible: return "general parameter incompatibility";
    case kAbortLength: return "data type does not match, length of service parameter does not match";
    case kAbortLengthHigh: return "data type does not match, length of service parameter too high";
    case kAbortLengthLow: return "data type does not match, length of service parameter too low";
    case kAbortNoSubindex: return "sub-index does not exist";
    case kAbortRange: return "invalid value for parameter";
    case kAbortRangeHigh: return "value of parameter written too high";
    case kAbortRangeLow: return "value of parameter written too low";
    case kAbortGeneral: return "general error";
    case kAbortTransfer: return "data cannot be transferred or stored to the application";
    case kAbortLocalControl: return "data cannot be transferred because of local control";
    case kAbortDeviceState: return "data cannot be transferred because of the present device state";
    default: return "unknown abort code";
  }
}

namespace {
CanFrame sdo_frame(std::uint32_t base, std::uint8_t node, std::uint8_t cs, std::uint16_t index,
                   std::uint8_t sub) noexcept {
  CanFrame f = make(base + node, 8);
  f.data[0] = cs;
  put_le(f, 1, 2, index);
  f.data[3] = sub;
  return f;
}
std::uint8_t clamp_size(std::uint8_t size) noexcept { return size < 1 ? 1 : (size > 4 ? 4 : size); }
std::uint32_t mask_bytes(std::uint32_t v, std::uint8_t n) noexcept {
  return n >= 4 ? v : (v & ((1u << (8 * n)) - 1u));
}
}  // namespace

CanFrame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t size) noexcept {
  const std::uint8_t n = clamp_size(size);
  CanFrame f = sdo_frame(kCobSdoRx, node, static_cast<std::uint8_t>(0x20 | ((4 - n) << 2) | 0x03), index, sub);
  put_le(f, 4, n, value);
  return f;
}

CanFrame sdo_upload(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(kCobSdoRx, node, 0x40, index, sub);
}

CanFrame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                   bool to_server) noexcept {
  CanFrame f = sdo_frame(to_server ? kCobSdoRx : kCobSdoTx, node, 0x80, index, sub);
  put_le(f, 4, 4, code);
  return f;
}

CanFrame sdo_download_ok(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(kCobSdoTx, node, 0x60, index, sub);
}

CanFrame sdo_upload_ok(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                       std::uint8_t size) noexcept {
  const std::uint8_t n = clamp_size(size);
  CanFrame f = sdo_frame(kCobSdoTx, node, static_cast<std::uint8_t>(0x40 | ((4 - n) << 2) | 0x03), index, sub);
  put_le(f, 4, n, value);
  return f;
}

std::optional<SdoMessage> decode_sdo(const CanFrame& f) noexcept {
  if (!plain(f) || f.dlc != 8) return std::nullopt;
  const bool from_client = f.id > kCobSdoRx && f.id <= kCobSdoRx + 127;
  const bool from_server = f.id > kCobSdoTx && f.id <= kCobSdoTx + 127;
  if (!from_client && !from_server) return std::nullopt;
  SdoMessage m;
  m.node = static_cast<std::uint8_t>(f.id - (from_client ? kCobSdoRx : kCobSdoTx));
  m.index = static_cast<std::uint16_t>(get_le(f, 1, 2));
  m.sub = f.data[3];
  const std::uint8_t cs = f.data[0];
  const unsigned spec = cs >> 5;
  const bool expedited = (cs & 0x02) != 0;
  const bool sized = (cs & 0x01) != 0;
  const std::uint8_t n = sized ? static_cast<std::uint8_t>(4 - ((cs >> 2) & 0x03)) : 4;
  if (spec == 4) {
    m.kind = SdoKind::kAbort;
    m.value = get_le(f, 4, 4);
    return m;
  }
  if (from_client) {
    if (spec == 1 && expedited) {
      m.kind = SdoKind::kDownloadRequest;
      m.size = sized ? n : 0;
      m.value = mask_bytes(get_le(f, 4, 4), n);
    } else if (spec == 2) {
      m.kind = SdoKind::kUploadRequest;
    }
  } else {
    if (spec == 3) {
      m.kind = SdoKind::kDownloadResponse;
    } else if (spec == 2 && expedited) {
      m.kind = SdoKind::kUploadResponse;
      m.size = sized ? n : 0;
      m.value = mask_bytes(get_le(f, 4, 4), n);
    }
  }
  return m;  // kUnsupported unless set above
}

}  // namespace gpt::canopen
