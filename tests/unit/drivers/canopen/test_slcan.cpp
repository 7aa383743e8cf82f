// The slcan (LAWICEL) codec and the adapter emulation.
#include <gtest/gtest.h>

#include <string>

#include "gpt/canopen/slcan.hpp"
#include "gpt/canopen/slcan_server.hpp"

using namespace gpt::canopen;
using namespace gpt::canopen::slcan;

namespace {
std::string enc(const CanFrame& f) {
  char buf[kMaxLine + 1];
  const std::size_t n = encode_frame(f, buf, sizeof buf);
  return std::string(buf, n);
}
CanFrame std_frame(std::uint32_t id, std::initializer_list<int> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}
Error parse(const char* s, Line& l) { return parse_line(std::string_view(s), l); }
}  // namespace

TEST(Slcan, EncodesFrames) {
  EXPECT_EQ(enc(std_frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0})), "t60184000100000000000\r");
  EXPECT_EQ(enc(std_frame(0x080, {})), "t0800\r");
  CanFrame ext = std_frame(0x1ABCDEF0, {0xDE, 0xAD});
  ext.extended = true;
  EXPECT_EQ(enc(ext), "T1ABCDEF02DEAD\r");
  CanFrame rtr = std_frame(0x701, {});
  rtr.remote = true;
  rtr.dlc = 1;
  EXPECT_EQ(enc(rtr), "r7011\r");
  rtr.extended = true;
  EXPECT_EQ(enc(rtr), "R000007011\r");
  CanFrame bad = std_frame(0x800, {});
  EXPECT_EQ(enc(bad), "");
  char small[8];
  EXPECT_EQ(encode_frame(std_frame(1, {}), small, sizeof small), 0u);
}

TEST(Slcan, ParsesFramesBothCasesAndTimestamps) {
  Line l;
  ASSERT_EQ(parse("t5816006001000000", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kFrame);
  EXPECT_EQ(l.frame.id, 0x581u);
  EXPECT_EQ(l.frame.dlc, 6);
  EXPECT_EQ(l.frame.data[0], 0x00);
  EXPECT_EQ(l.frame.data[1], 0x60);
  EXPECT_EQ(l.frame.data[2], 0x01);
  ASSERT_EQ(parse("t1832abcd", l), Error::kNone);
  EXPECT_EQ(l.frame.data[0], 0xAB);
  EXPECT_EQ(l.frame.data[1], 0xCD);
  EXPECT_FALSE(l.has_timestamp);
  ASSERT_EQ(parse("t1832ABCD1F40", l), Error::kNone);
  EXPECT_TRUE(l.has_timestamp);
  EXPECT_EQ(l.timestamp_ms, 0x1F40);
  ASSERT_EQ(parse("T1FFFFFFF0", l), Error::kNone);
  EXPECT_TRUE(l.frame.extended);
  EXPECT_EQ(l.frame.id, 0x1FFFFFFFu);
  ASSERT_EQ(parse("r7FF8", l), Error::kNone);
  EXPECT_TRUE(l.frame.remote);
  EXPECT_EQ(l.frame.dlc, 8);
  ASSERT_EQ(parse("R123456780", l), Error::kNone);
  EXPECT_TRUE(l.frame.remote && l.frame.extended);
}

TEST(Slcan, RejectsMalformedLines) {
  Line l;
  EXPECT_EQ(parse("t80000", l), Error::kBadId);            // 0x800 > 0x7FF
  EXPECT_EQ(parse("T200000000", l), Error::kBadId);        // > 29 bits
  EXPECT_EQ(parse("t1239", l), Error::kBadDlc);
  EXPECT_EQ(parse("t123A", l), Error::kBadDlc);
  EXPECT_EQ(parse("t12", l), Error::kBadLength);
  EXPECT_EQ(parse("t1232AB", l), Error::kBadLength);       // one byte short
  EXPECT_EQ(parse("t1232ABCDE", l), Error::kBadLength);    // one nibble over
  EXPECT_EQ(parse("t1232ABCDEF", l), Error::kBadLength);   // neither data nor stamp
  EXPECT_EQ(parse("t1G32ABCD", l), Error::kBadHex);
  EXPECT_EQ(parse("t1232ABCX", l), Error::kBadHex);
  EXPECT_EQ(parse("t1232ABCDFFFF", l), Error::kBadArgument);  // stamp beyond 59 999 ms
  EXPECT_EQ(parse("r1238AB", l), Error::kBadLength);       // remote frames carry no data
  EXPECT_EQ(parse("S9", l), Error::kBadArgument);
  EXPECT_EQ(parse("SA", l), Error::kBadArgument);
  EXPECT_EQ(parse("S", l), Error::kBadLength);
  EXPECT_EQ(parse("O1", l), Error::kBadLength);
  EXPECT_EQ(parse("Z2", l), Error::kBadArgument);
  EXPECT_EQ(parse("x", l), Error::kUnknownCommand);
  EXPECT_EQ(parse("t1238000000000000000000000000000", l), Error::kTooLong);
}

TEST(Slcan, CommandSet) {
  Line l;
  ASSERT_EQ(parse("S6", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kBitrate);
  EXPECT_EQ(l.arg, 6);
  EXPECT_EQ(bitrate_of(6), 500000u);
  EXPECT_EQ(bitrate_of(8), 1000000u);
  EXPECT_EQ(bitrate_of(9), 0u);
  EXPECT_EQ(bitrate_code(125000), 4);
  EXPECT_EQ(bitrate_code(33333), -1);
  ASSERT_EQ(parse("O", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kOpen);
  ASSERT_EQ(parse("C", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kClose);
  ASSERT_EQ(parse("", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kOk);
  ASSERT_EQ(parse("z", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kTxAck);
  ASSERT_EQ(parse("Z", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kTxAck);
  ASSERT_EQ(parse("Z1", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kTimestamps);
  ASSERT_EQ(parse("V1013", l), Error::kNone);
  EXPECT_EQ(l.kind, Kind::kVersion);
  ASSERT_EQ(parse("F0C", l), Error::kNone);
  EXPECT_EQ(l.arg, 0x0C);
}

TEST(Slcan, SplitterHandlesBellOverflowAndLf) {
  LineSplitter s;
  std::string lines;
  int bells = 0, overflows = 0;
  const std::string in = std::string("t0800\r\n\a") + std::string(40, 'x') + "\rO\r";
  for (char c : in) {
    switch (s.feed(c)) {
      case LineSplitter::Event::kLine: lines += std::string(s.line()) + "|"; break;
      case LineSplitter::Event::kErrorAnswer: ++bells; break;
      case LineSplitter::Event::kOverflow: ++overflows; break;
      default: break;
    }
  }
  EXPECT_EQ(lines, "t0800|O|");
  EXPECT_EQ(bells, 1);
  EXPECT_EQ(overflows, 1);
}

TEST(SlcanAdapter, FollowsTheLawicelRules) {
  SlcanAdapter a;
  Outbox bus;
  std::string r;
  a.feed("t0800\r", 6, bus, r);
  EXPECT_EQ(r, "\a") << "closed: no frames";
  r.clear();
  a.feed("O\r", 2, bus, r);
  EXPECT_EQ(r, "\a") << "no bit rate yet";
  r.clear();
  a.feed("S6\rO\r", 5, bus, r);
  EXPECT_EQ(r, "\r\r");
  EXPECT_TRUE(a.is_open());
  EXPECT_EQ(a.bitrate_code(), 6);
  r.clear();
  a.feed("S4\r", 3, bus, r);
  EXPECT_EQ(r, "\a") << "bit rate only while closed";
  r.clear();
  a.feed("t701105\rT000001230\rbogus\r", 25, bus, r);
  EXPECT_EQ(r, "z\rZ\r\a");
  EXPECT_EQ(bus.size(), 2u);
  EXPECT_EQ(a.errors(), 4u);
  r.clear();
  a.deliver(std_frame(0x181, {0x37, 0x02}), 0.0, r);
  EXPECT_EQ(r, "t18123702\r");
  r.clear();
  a.feed("C\rC\r", 4, bus, r);
  EXPECT_EQ(r, "\r\a");
  r.clear();
  a.deliver(std_frame(0x181, {0x37}), 0.0, r);
  EXPECT_EQ(r, "") << "closed: nothing delivered";
}

TEST(SlcanAdapter, TimestampsAfterZ1) {
  SlcanAdapter a;
  Outbox bus;
  std::string r;
  a.feed("S8\rZ1\rO\r", 8, bus, r);
  ASSERT_EQ(r, "\r\r\r");
  r.clear();
  a.deliver(std_frame(0x080, {}), 61.5, r);  // 61 500 ms wraps to 1 500 = 0x05DC
  EXPECT_EQ(r, "t080005DC\r");
  Line l;
  ASSERT_EQ(parse_line(std::string_view(r.data(), r.size() - 1), l), Error::kNone);
  EXPECT_TRUE(l.has_timestamp);
  EXPECT_EQ(l.timestamp_ms, 1500);
}

TEST(SlcanDrive, AnswersSdoThroughTheAdapter) {
  SlcanDrive d;
  std::string r;
  d.poll(0.0, r);
  EXPECT_EQ(r, "") << "boot-up is lost while the channel is closed";
  const std::string cmd = "S6\rO\rt60184000100000000000\r";
  d.feed(cmd.data(), cmd.size(), 0.001, r);
  EXPECT_EQ(r, "\r\rz\rt58184300100092010200\r");
}
