// libFuzzer target: the slcan (LAWICEL) codec on both sides. The input is a
// byte stream; the first byte steps the time.
// (1) The host side: split into lines and parse each; every frame parsed
//     must encode back to a line that parses to the same frame.
// (2) The adapter side: the same bytes as host input to the emulated adapter
//     with a CiA 402 drive behind it; every byte it answers must form lines
//     that parse (or be CR/BEL), and the drive's torque stays within 0x6072.
// Invariants broken → abort (a finding). No crash, no sanitizer report.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "gpt/canopen/slcan.hpp"
#include "gpt/canopen/slcan_server.hpp"

using namespace gpt::canopen;
using namespace gpt::canopen::slcan;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const double dt_s = (data[0] + 1) * 1e-4;
  const char* bytes = reinterpret_cast<const char*>(data + 1);
  const std::size_t n = size - 1;

  LineSplitter split;
  for (std::size_t i = 0; i < n; ++i) {
    if (split.feed(bytes[i]) != LineSplitter::Event::kLine) continue;
    if (split.line().size() > kMaxLine) std::abort();
    Line l;
    if (parse_line(split.line(), l) != Error::kNone || l.kind != Kind::kFrame) continue;
    if (!valid(l.frame)) std::abort();
    char buf[kMaxLine + 1];
    const std::size_t k = encode_frame(l.frame, buf, sizeof buf);
    if (k == 0 || buf[k - 1] != kCr) std::abort();
    Line back;
    if (parse_line(std::string_view(buf, k - 1), back) != Error::kNone || !(back.frame == l.frame)) std::abort();
  }

  SlcanDrive drive;
  std::string reply;
  double t = 0.0;
  drive.poll(t, reply);
  for (std::size_t at = 0; at < n; at += 7) {
    const std::size_t chunk = n - at < 7 ? n - at : 7;
    drive.feed(bytes + at, chunk, t, reply);
    t += dt_s;
    drive.poll(t, reply);
    const int max = static_cast<int>(*drive.drive().object(0x6072, 0));
    const int tq = drive.drive().torque_permille();
    if (tq > max || tq < -max) std::abort();
  }
  LineSplitter answers;
  for (char c : reply) {
    if (answers.feed(c) != LineSplitter::Event::kLine) continue;
    Line l;
    if (parse_line(answers.line(), l) != Error::kNone) std::abort();
  }
  return 0;
}
