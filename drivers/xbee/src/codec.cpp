// XBee API frames and the wearable payload; see gpt/xbee/codec.hpp.
#include "gpt/xbee/codec.hpp"

namespace gpt::xbee {

namespace {

std::uint16_t be16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>((static_cast<unsigned>(p[0]) << 8) | p[1]);
}
std::uint64_t be64(const std::uint8_t* p) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return v;
}
int popcount16(std::uint16_t v) noexcept {
  int n = 0;
  for (; v != 0; v = static_cast<std::uint16_t>(v & (v - 1))) ++n;
  return n;
}

}  // namespace

std::uint8_t checksum(const std::uint8_t* data, std::size_t n) noexcept {
  unsigned sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += data[i];
  return static_cast<std::uint8_t>(0xFFu - (sum & 0xFFu));
}

std::size_t encode_frame(const std::uint8_t* data, std::size_t n, ApiMode mode, std::uint8_t* out,
                         std::size_t cap) noexcept {
  if (n == 0 || n > kMaxFrameData || out == nullptr) return 0;
  std::size_t k = 0;
  auto put = [&](std::uint8_t b) noexcept {
    if (mode == ApiMode::kEscaped && needs_escape(b)) {
      if (k + 2 > cap) return false;
      out[k++] = kEscape;
      out[k++] = static_cast<std::uint8_t>(b ^ 0x20);
      return true;
    }
    if (k + 1 > cap) return false;
    out[k++] = b;
    return true;
  };
  if (cap < 1) return 0;
  out[k++] = kDelimiter;
  if (!put(static_cast<std::uint8_t>(n >> 8)) || !put(static_cast<std::uint8_t>(n & 0xFF))) return 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!put(data[i])) return 0;
  if (!put(checksum(data, n))) return 0;
  return k;
}

RxKind decode_rx(const std::uint8_t* d, std::size_t n, RxFrame& out) noexcept {
  out = RxFrame{};
  if (n == 0) return RxKind::kMalformed;
  out.api_id = d[0];
  switch (d[0]) {
    case kRx64:
      if (n < 11) return RxKind::kMalformed;
      out.src64 = be64(d + 1);
      out.rssi_dBm_neg = d[9];
      out.options = d[10];
      out.rf = d + 11;
      out.rf_len = n - 11;
      return RxKind::kData;
    case kRx16:
      if (n < 5) return RxKind::kMalformed;
      out.src16 = be16(d + 1);
      out.rssi_dBm_neg = d[3];
      out.options = d[4];
      out.rf = d + 5;
      out.rf_len = n - 5;
      return RxKind::kData;
    case kZigbeeRx:
      if (n < 12) return RxKind::kMalformed;
      out.src64 = be64(d + 1);
      out.src16 = be16(d + 9);
      out.options = d[11];
      out.rf = d + 12;
      out.rf_len = n - 12;
      return RxKind::kData;
    case kRxIo64:
    case kRxIo16: {
      const std::size_t hdr = d[0] == kRxIo64 ? 11 : 5;
      if (n < hdr + 3) return RxKind::kMalformed;
      if (d[0] == kRxIo64) {
        out.src64 = be64(d + 1);
      } else {
        out.src16 = be16(d + 1);
      }
      out.rssi_dBm_neg = d[hdr - 2];
      out.options = d[hdr - 1];
      const unsigned samples = d[hdr];
      const std::uint16_t chmask = be16(d + hdr + 1);
      if (samples == 0 || (chmask & 0x8000u) != 0) return RxKind::kMalformed;
      const std::uint16_t dmask = static_cast<std::uint16_t>(chmask & 0x01FFu);
      const int adcs = popcount16(static_cast<std::uint16_t>((chmask >> 9) & 0x3Fu));
      const std::size_t per = (dmask != 0 ? 2u : 0u) + 2u * static_cast<std::size_t>(adcs);
      if (per == 0 || n != hdr + 3 + per * samples) return RxKind::kMalformed;
      out.dio_mask = dmask;
      out.has_digital = dmask != 0;
      if (out.has_digital) {
        const std::uint8_t* last = d + hdr + 3 + per * (samples - 1);
        out.dio = static_cast<std::uint16_t>(be16(last) & dmask);
      }
      return RxKind::kIoSample;
    }
    case kZigbeeIo: {
      if (n < 16) return RxKind::kMalformed;
      out.src64 = be64(d + 1);
      out.src16 = be16(d + 9);
      out.options = d[11];
      if (d[12] != 1) return RxKind::kMalformed;  // Zigbee modules always send one sample
      const std::uint16_t dmask = be16(d + 13);
      const std::uint8_t amask = d[15];
      const std::size_t need = 16 + (dmask != 0 ? 2u : 0u) + 2u * static_cast<std::size_t>(popcount16(amask));
      if (n != need || (dmask == 0 && amask == 0)) return RxKind::kMalformed;
      out.dio_mask = dmask;
      out.has_digital = dmask != 0;
      if (out.has_digital) out.dio = static_cast<std::uint16_t>(be16(d + 16) & dmask);
      return RxKind::kIoSample;
    }
    default: return RxKind::kOther;
  }
}

bool decode_payload(const std::uint8_t* rf, std::size_t n, Payload& out) noexcept {
  if (rf == nullptr || (n != 5 && n != 6) || rf[0] != kPayloadVersion) return false;
  Payload p;
  p.seq = be16(rf + 1);
  p.mask = be16(rf + 3);
  if ((p.mask & 0xF000u) != 0) return false;
  if (n == 6) {
    p.battery_pct = rf[5];
    if (p.battery_pct > 100 && p.battery_pct != kBatteryUnknown) return false;
  }
  out = p;
  return true;
}

std::size_t encode_payload(const Payload& p, std::uint8_t* out, bool with_battery) noexcept {
  out[0] = kPayloadVersion;
  out[1] = static_cast<std::uint8_t>(p.seq >> 8);
  out[2] = static_cast<std::uint8_t>(p.seq & 0xFF);
  out[3] = static_cast<std::uint8_t>((p.mask >> 8) & 0x0F);
  out[4] = static_cast<std::uint8_t>(p.mask & 0xFF);
  if (!with_battery) return 5;
  out[5] = p.battery_pct;
  return 6;
}

bool SeqTracker::accept(std::uint16_t seq) noexcept {
  if (!have) {
    have = true;
    last = seq;
    return true;
  }
  const std::uint16_t d = static_cast<std::uint16_t>(seq - last);
  if (d == 0) {
    ++duplicates;
    return false;
  }
  if (d <= kMaxGap) {
    gaps += static_cast<std::uint32_t>(d - 1);
  } else {
    ++restarts;
  }
  last = seq;
  return true;
}

}  // namespace gpt::xbee
