// libFuzzer target: the microcontroller protocol's stream receiver, the
// COBS decoder alone, and the device side's handshake/set-point logic.
// Invariants: no crash or sanitizer report; every message handed out
// re-encodes to a frame that decodes to the same bytes; COBS decode never
// writes past its buffer; the device side's outputs are finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "gpt/mcu/protocol.hpp"

using namespace gpt::mcu;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Stream s;
  std::uint32_t handed = 0;
  s.feed(data, size, [&](const Message& m) {
    ++handed;
    std::uint8_t w[kMaxWire];
    const std::size_t n = encode(m, w);
    if (n < 2 || n > kMaxWire || w[n - 1] != 0) std::abort();
    Message back;
    if (decode(w, n - 1, back) != DecodeError::kOk || back.type != m.type) std::abort();
    std::uint8_t w2[kMaxWire];
    if (encode(back, w2) != n || std::memcmp(w, w2, n) != 0) std::abort();
  });
  if (handed != s.counters().frames) std::abort();

  std::uint8_t out[64];
  const std::size_t n = size < 64 ? size : 64;
  const long k = cobs_decode(data, n, out, sizeof out);
  if (k > static_cast<long>(sizeof out)) std::abort();

  DeviceSide dev(kCapBrake | kCapMotor, 500);
  std::uint8_t reply[8 * kMaxWire];
  double t = 0.0;
  for (std::size_t i = 0; i < size; i += 16) {
    const std::size_t len = size - i < 16 ? size - i : 16;
    (void)dev.feed(data + i, len, t, reply, sizeof reply);
    double b = 0, m = 0;
    dev.outputs(t, b, m);
    if (!std::isfinite(b) || !std::isfinite(m) || b < 0.0) std::abort();
    t += 0.01;
  }
  return 0;
}
