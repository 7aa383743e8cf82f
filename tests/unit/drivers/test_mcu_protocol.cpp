// Microcontroller protocol: CRC-16/CCITT-FALSE vectors, COBS edge cases
// (zero runs, 254-byte blocks), message round trips, every malformed form,
// the device side's handshake and command timeout.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "gpt/mcu/protocol.hpp"

using namespace gpt::mcu;
using Bytes = std::vector<std::uint8_t>;

namespace {

Bytes enc(const Bytes& in) {
  Bytes out(in.size() + in.size() / 254 + 2);
  out.resize(cobs_encode(in.data(), in.size(), out.data(), out.size()));
  return out;
}
Bytes dec(const Bytes& in, bool* ok = nullptr) {
  Bytes out(in.size() + 1);
  const long n = cobs_decode(in.data(), in.size(), out.data(), out.size());
  if (ok != nullptr) *ok = n >= 0;
  out.resize(n < 0 ? 0 : static_cast<std::size_t>(n));
  return out;
}
Bytes seq(int from, int to) {
  Bytes b;
  for (int i = from; i <= to; ++i) b.push_back(static_cast<std::uint8_t>(i));
  return b;
}
Bytes cat(Bytes a, const Bytes& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST(McuCrc, CcittFalseVectors) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16_ccitt_false(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x29B1);
  EXPECT_EQ(crc16_ccitt_false(nullptr, 0), 0xFFFF);
  const Bytes a = {'A'};
  EXPECT_EQ(crc16_ccitt_false(a.data(), a.size()), 0xB915);
  const Bytes z(256, 0x00);
  // Incremental equals one pass.
  const std::uint16_t half = crc16_ccitt_false(z.data(), 100);
  EXPECT_EQ(crc16_ccitt_false(z.data() + 100, 156, half), crc16_ccitt_false(z.data(), 256));
}

TEST(McuCobs, PublishedExamples) {
  // The examples of Cheshire & Baker's encoding (as tabulated on Wikipedia).
  EXPECT_EQ(enc({0x00}), Bytes({0x01, 0x01}));
  EXPECT_EQ(enc({0x00, 0x00}), Bytes({0x01, 0x01, 0x01}));
  EXPECT_EQ(enc({0x00, 0x11, 0x00}), Bytes({0x01, 0x02, 0x11, 0x01}));
  EXPECT_EQ(enc({0x11, 0x22, 0x00, 0x33}), Bytes({0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(enc({0x11, 0x22, 0x33, 0x44}), Bytes({0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(enc({0x11, 0x00, 0x00, 0x00}), Bytes({0x02, 0x11, 0x01, 0x01, 0x01}));
  EXPECT_EQ(enc(seq(1, 254)), cat({0xFF}, seq(1, 254)));
  EXPECT_EQ(enc(seq(0, 254)), cat(Bytes{0x01, 0xFF}, seq(1, 254)));
  EXPECT_EQ(enc(seq(1, 255)), cat(cat({0xFF}, seq(1, 254)), {0x02, 0xFF}));
  EXPECT_EQ(enc(cat(seq(2, 255), {0x00})), cat(cat({0xFF}, seq(2, 255)), {0x01, 0x01}));
  EXPECT_EQ(enc(cat(seq(3, 255), {0x00, 0x01})), cat(cat({0xFE}, seq(3, 255)), {0x02, 0x01}));
  EXPECT_EQ(enc({}), Bytes({0x01}));
}

TEST(McuCobs, RoundTripsZeroRunsAndBlockBoundaries) {
  std::mt19937 rng(3);
  std::vector<Bytes> cases = {{}, Bytes(1, 0), Bytes(300, 0), Bytes(253, 7), Bytes(254, 7), Bytes(255, 7),
                              Bytes(508, 7), Bytes(509, 7)};
  for (int k = 0; k < 300; ++k) {
    Bytes b(rng() % 700);
    for (auto& x : b) x = static_cast<std::uint8_t>(rng() % 3 == 0 ? 0 : rng());
    cases.push_back(b);
  }
  for (const Bytes& c : cases) {
    const Bytes e = enc(c);
    for (std::uint8_t x : e) ASSERT_NE(x, 0);
    EXPECT_LE(e.size(), c.size() + c.size() / 254 + 1);
    bool ok = false;
    EXPECT_EQ(dec(e, &ok), c);
    EXPECT_TRUE(ok);
  }
  // A decoder also takes the non-minimal form with a trailing empty block.
  EXPECT_EQ(dec(cat(cat({0xFF}, seq(1, 254)), {0x01})), seq(1, 254));
}

TEST(McuCobs, Malformed) {
  bool ok = true;
  dec({0x05, 0x11, 0x22}, &ok);  // code runs past the end
  EXPECT_FALSE(ok);
  dec({0x03, 0x11, 0x00, 0x22}, &ok);  // a zero inside
  EXPECT_FALSE(ok);
  dec({0x00}, &ok);
  EXPECT_FALSE(ok);
  std::uint8_t small[2];
  const Bytes in = {0x05, 1, 2, 3, 4};
  EXPECT_EQ(cobs_decode(in.data(), in.size(), small, sizeof small), -1);  // output too small
  EXPECT_EQ(cobs_encode(in.data(), in.size(), small, sizeof small), 0u);
}

TEST(McuMessages, RoundTripEveryType) {
  std::uint8_t w[kMaxWire];
  Message m;
  Stream s;
  std::vector<Message> got;
  auto sink = [&](const Message& x) { got.push_back(x); };

  Sensor se{0xFFFE, 123456789u, 0xFFFFFFF0u, 1234, -22241, kStatusSonarNew | kStatusTimedOut};
  std::size_t n = encode(se, w);
  EXPECT_EQ(w[n - 1], 0x00);
  for (std::size_t i = 0; i + 1 < n; ++i) EXPECT_NE(w[i], 0x00);
  s.feed(w, n, sink);
  Setpoint sp{7, 2500, -1500, 1};
  n = encode(sp, w);
  s.feed(w, n, sink);
  n = encode(Hello{}, w);
  s.feed(w, n, sink);
  HelloReply hr{1, 3, kCapBrake | kCapMotor, 500, 100};
  n = encode(hr, w);
  s.feed(w, n, sink);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].type, kSensor);
  EXPECT_EQ(got[0].sensor.seq, 0xFFFE);
  EXPECT_EQ(got[0].sensor.mcu_time_ms, 123456789u);
  EXPECT_EQ(got[0].sensor.encoder, 0xFFFFFFF0u);
  EXPECT_EQ(got[0].sensor.sonar_mm, 1234);
  EXPECT_EQ(got[0].sensor.load_cN, -22241);
  EXPECT_EQ(got[0].sensor.status, kStatusSonarNew | kStatusTimedOut);
  EXPECT_EQ(got[1].type, kSetpoint);
  EXPECT_EQ(got[1].setpoint.brake_mA, 2500);
  EXPECT_EQ(got[1].setpoint.motor_mA, -1500);
  EXPECT_EQ(got[1].setpoint.flags, 1);
  EXPECT_EQ(got[2].type, kHello);
  EXPECT_EQ(got[2].hello.major, kVersionMajor);
  EXPECT_EQ(got[3].reply.minor, 3);
  EXPECT_EQ(got[3].reply.report_Hz, 500);
  EXPECT_EQ(got[3].reply.command_timeout_ms, 100);
  EXPECT_EQ(s.counters().frames, 4u);
  EXPECT_EQ(s.bad(), 0u);
}

TEST(McuMessages, EveryMalformedFormIsCountedAndTheStreamRecovers) {
  std::uint8_t w[kMaxWire];
  Stream s;
  int good = 0;
  auto sink = [&](const Message&) { ++good; };
  const std::size_t n = encode(Sensor{}, w);
  const Bytes frame(w, w + n);

  Bytes flipped = frame;  // one bit flipped in the payload: CRC (or COBS) fails
  flipped[5] ^= 0x04;
  s.feed(flipped.data(), flipped.size(), sink);
  EXPECT_EQ(s.counters().bad_crc + s.counters().bad_cobs, 1u);

  Bytes cut(frame.begin(), frame.begin() + 6);  // truncated, then a delimiter
  cut.push_back(0);
  s.feed(cut.data(), cut.size(), sink);

  auto body = [&](Bytes b) {  // a well-framed body with a good CRC
    const std::uint16_t c = crc16_ccitt_false(b.data(), b.size());
    b.push_back(static_cast<std::uint8_t>(c >> 8));
    b.push_back(static_cast<std::uint8_t>(c & 0xFF));
    Bytes e = enc(b);
    e.push_back(0);
    return e;
  };
  const Bytes unknown = body({0x55, 1, 2, 3});
  const Bytes wrong_len = body({kSetpoint, 1, 2, 3});
  const Bytes bad_magic = body({kHello, 'X', 'P', 1, 0});
  const Bytes too_short = body({});
  for (const Bytes* b : {&unknown, &wrong_len, &bad_magic, &too_short}) s.feed(b->data(), b->size(), sink);
  EXPECT_EQ(s.counters().bad_type, 3u);

  const Bytes flood(200, 0x42);  // no delimiter for longer than any frame
  s.feed(flood.data(), flood.size(), sink);
  EXPECT_EQ(s.counters().overruns, 1u);
  const Bytes zeros(5, 0);  // idle delimiters are nothing
  s.feed(zeros.data(), zeros.size(), sink);

  EXPECT_EQ(good, 0);
  s.feed(frame.data(), frame.size(), sink);
  EXPECT_EQ(good, 1);
  EXPECT_EQ(s.bad(), 7u);
}

TEST(McuEncoder, WrapSafe) {
  EncoderUnwrap u;
  EXPECT_EQ(u.update(0xFFFFFFF0u), 0);
  EXPECT_EQ(u.update(0x00000010u), 32);  // wrapped forwards
  EXPECT_EQ(u.update(0xFFFFFFF8u), 8);   // and back
  u.rebase();
  EXPECT_EQ(u.update(12345u), 8);  // a new origin keeps the total
  EXPECT_EQ(u.update(12345u + 4000u), 4008);
}

TEST(McuDeviceSide, HandshakeSetpointAndCommandTimeout) {
  DeviceSide dev(kCapBrake | kCapMotor | kCapEncoder, 500, 100);
  std::uint8_t w[kMaxWire];
  std::uint8_t reply[4 * kMaxWire];
  double b = -1, m = -1;

  // A set-point before the handshake is ignored.
  std::size_t n = encode(Setpoint{1, 1000, 500, 1}, w);
  EXPECT_EQ(dev.feed(w, n, 0.0, reply, sizeof reply), 0u);
  dev.outputs(0.0, b, m);
  EXPECT_EQ(b, 0.0);
  EXPECT_EQ(dev.setpoints(), 0u);

  n = encode(Hello{}, w);
  const std::size_t r = dev.feed(w, n, 0.0, reply, sizeof reply);
  ASSERT_GT(r, 0u);
  Stream s;
  HelloReply got{};
  s.feed(reply, r, [&](const Message& x) { got = x.reply; });
  EXPECT_EQ(got.major, kVersionMajor);
  EXPECT_EQ(got.command_timeout_ms, 100);
  EXPECT_EQ(got.caps, kCapBrake | kCapMotor | kCapEncoder);

  n = encode(Setpoint{2, 1500, -700, 1}, w);
  dev.feed(w, n, 1.000, reply, sizeof reply);
  dev.outputs(1.050, b, m);
  EXPECT_DOUBLE_EQ(b, 1.5);
  EXPECT_DOUBLE_EQ(m, -0.7);
  dev.outputs(1.099, b, m);
  EXPECT_DOUBLE_EQ(b, 1.5);
  // Commands stop: after 100 ms both outputs are zero.
  dev.outputs(1.101, b, m);
  EXPECT_EQ(b, 0.0);
  EXPECT_EQ(m, 0.0);
  EXPECT_TRUE(dev.timed_out(1.101));
  // A new set-point brings them back; enable off zeroes them.
  dev.feed(w, n, 2.0, reply, sizeof reply);
  dev.outputs(2.01, b, m);
  EXPECT_DOUBLE_EQ(b, 1.5);
  n = encode(Setpoint{3, 1500, -700, 0}, w);
  dev.feed(w, n, 2.02, reply, sizeof reply);
  dev.outputs(2.03, b, m);
  EXPECT_EQ(b, 0.0);
  // A reconnect forgets the host.
  dev.reset();
  EXPECT_FALSE(dev.greeted());
  dev.outputs(2.03, b, m);
  EXPECT_EQ(m, 0.0);
}
