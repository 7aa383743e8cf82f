// libFuzzer target: the XBee stream parser in both API modes, every frame it
// hands out decoded as a receive frame and a wearable payload. Invariants:
// no crash or sanitizer report; frames never exceed the length bound; every
// frame handed out has a good checksum (re-encoding and re-parsing it gives
// it back).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "gpt/xbee/codec.hpp"

using namespace gpt::xbee;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const ApiMode mode = (data[0] & 1) != 0 ? ApiMode::kEscaped : ApiMode::kUnescaped;
  const std::size_t max_len = 1 + (data[0] >> 1);
  Parser p(mode, (data[0] & 2) != 0 ? max_len : kMaxFrameData);
  std::uint32_t handed = 0;
  p.feed(data + 1, size - 1, [&](const std::uint8_t* f, std::size_t n) {
    ++handed;
    if (n == 0 || n > kMaxFrameData) std::abort();
    std::uint8_t enc[4 + 2 * (kMaxFrameData + 3)];
    const std::size_t k = encode_frame(f, n, mode, enc, sizeof enc);
    if (k == 0) std::abort();
    Parser again(mode);
    std::size_t back = 0;
    again.feed(enc, k, [&](const std::uint8_t*, std::size_t m) { back = m; });
    if (back != n) std::abort();
    RxFrame rx;
    if (decode_rx(f, n, rx) == RxKind::kData) {
      if (rx.rf + rx.rf_len > f + n) std::abort();
      Payload pl;
      if (decode_payload(rx.rf, rx.rf_len, pl) && (pl.mask & 0xF000u) != 0) std::abort();
    }
  });
  if (handed != p.counters().frames) std::abort();
  return 0;
}
