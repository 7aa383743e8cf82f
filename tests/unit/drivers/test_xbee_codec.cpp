// XBee API frame codec and the wearable payload: Digi's published example
// frames, escaping round trips, resynchronisation, every malformed form.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "gpt/xbee/codec.hpp"

using namespace gpt::xbee;
using Bytes = std::vector<std::uint8_t>;

namespace {

// Digi's examples (XBee Zigbee manual; checked vectors in the field notes).
const Bytes kDigi90 = {0x7E, 0x00, 0x12, 0x90, 0x00, 0x13, 0xA2, 0x00, 0x40, 0x52, 0x2B,
                       0xAA, 0x7D, 0x84, 0x01, 0x52, 0x78, 0x44, 0x61, 0x74, 0x61, 0x0D};
const Bytes kDigi92 = {0x7E, 0x00, 0x14, 0x92, 0x00, 0x13, 0xA2, 0x00, 0x40, 0x52, 0x2B, 0xAA, 0x7D,
                       0x84, 0x01, 0x01, 0x00, 0x1C, 0x02, 0x00, 0x14, 0x02, 0x25, 0xF5};

struct Collect {
  std::vector<Bytes> frames;
  void operator()(const std::uint8_t* d, std::size_t n) { frames.emplace_back(d, d + n); }
};

std::vector<Bytes> parse(const Bytes& in, ApiMode mode, ParserCounters* c = nullptr) {
  Parser p(mode);
  Collect col;
  p.feed(in.data(), in.size(), col);
  if (c != nullptr) *c = p.counters();
  return col.frames;
}

Bytes frame(const Bytes& data, ApiMode mode) {
  Bytes out(4 + 2 * (data.size() + 3));
  const std::size_t n = encode_frame(data.data(), data.size(), mode, out.data(), out.size());
  out.resize(n);
  return out;
}

Bytes wearable_rx(std::uint8_t api, const Payload& pl) {
  Bytes d{api};
  if (api == kRx64 || api == kZigbeeRx) d.insert(d.end(), {0x00, 0x13, 0xA2, 0x00, 0x40, 0x52, 0x2B, 0xAA});
  if (api == kRx16 || api == kZigbeeRx) d.insert(d.end(), {0x7D, 0x84});
  if (api != kZigbeeRx) d.push_back(40);  // RSSI
  d.push_back(0x01);                       // options
  std::uint8_t rf[6];
  const std::size_t n = encode_payload(pl, rf);
  d.insert(d.end(), rf, rf + n);
  return d;
}

}  // namespace

TEST(XbeeChecksum, DigiExamples) {
  EXPECT_EQ(checksum(kDigi90.data() + 3, 0x12), 0x0D);
  EXPECT_EQ(checksum(kDigi92.data() + 3, 0x14), 0xF5);
}

TEST(XbeeParse, Digi90InMode1) {
  ParserCounters c;
  const auto f = parse(kDigi90, ApiMode::kUnescaped, &c);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(c.frames, 1u);
  RxFrame rx;
  ASSERT_EQ(decode_rx(f[0].data(), f[0].size(), rx), RxKind::kData);
  EXPECT_EQ(rx.api_id, 0x90);
  EXPECT_EQ(rx.src64, 0x0013A20040522BAAull);
  EXPECT_EQ(rx.src16, 0x7D84);
  EXPECT_EQ(rx.options, 0x01);
  EXPECT_EQ(Bytes(rx.rf, rx.rf + rx.rf_len), Bytes({'R', 'x', 'D', 'a', 't', 'a'}));
}

TEST(XbeeParse, Digi90UnescapedIsBadInMode2AndGoodOnceEscaped) {
  // In API mode 2 the 0x7D of the source address must be sent as 7D 5D.
  ParserCounters c;
  EXPECT_TRUE(parse(kDigi90, ApiMode::kEscaped, &c).empty());
  EXPECT_EQ(c.bad_escape, 1u);
  const Bytes esc = frame(Bytes(kDigi90.begin() + 3, kDigi90.end() - 1), ApiMode::kEscaped);
  // Both the 0x13 of the 64-bit address and the 0x7D of the 16-bit one are escaped.
  EXPECT_EQ(esc.size(), kDigi90.size() + 2);
  EXPECT_EQ(Bytes(esc.begin() + 5, esc.begin() + 7), Bytes({0x7D, 0x33}));
  EXPECT_EQ(Bytes(esc.begin() + 13, esc.begin() + 15), Bytes({0x7D, 0x5D}));
  const auto f = parse(esc, ApiMode::kEscaped);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0], Bytes(kDigi90.begin() + 3, kDigi90.end() - 1));
}

TEST(XbeeParse, Digi92IoSample) {
  const auto f = parse(kDigi92, ApiMode::kUnescaped);
  ASSERT_EQ(f.size(), 1u);
  RxFrame rx;
  ASSERT_EQ(decode_rx(f[0].data(), f[0].size(), rx), RxKind::kIoSample);
  EXPECT_TRUE(rx.has_digital);
  EXPECT_EQ(rx.dio_mask, 0x001C);  // DIO2, DIO3, DIO4 sampled
  EXPECT_EQ(rx.dio, 0x0014);       // DIO2 and DIO4 high
}

TEST(XbeeEncode, Mode1MatchesDigi) {
  EXPECT_EQ(frame(Bytes(kDigi90.begin() + 3, kDigi90.end() - 1), ApiMode::kUnescaped), kDigi90);
  EXPECT_EQ(frame(Bytes(kDigi92.begin() + 3, kDigi92.end() - 1), ApiMode::kUnescaped), kDigi92);
}

TEST(XbeeEncode, RefusesEmptyOversizedAndShortBuffers) {
  std::uint8_t out[600];
  const Bytes big(kMaxFrameData + 1, 0x55);
  EXPECT_EQ(encode_frame(nullptr, 0, ApiMode::kEscaped, out, sizeof out), 0u);
  EXPECT_EQ(encode_frame(big.data(), big.size(), ApiMode::kEscaped, out, sizeof out), 0u);
  const Bytes d = {0x7E, 0x7E, 0x7E};
  EXPECT_EQ(encode_frame(d.data(), d.size(), ApiMode::kEscaped, out, 8), 0u);  // needs 1+2+6+1
  EXPECT_EQ(encode_frame(d.data(), d.size(), ApiMode::kEscaped, out, 10), 10u);
}

TEST(XbeeEscape, RoundTripOfEveryByteValueBothModes) {
  for (ApiMode mode : {ApiMode::kUnescaped, ApiMode::kEscaped}) {
    Bytes data;
    for (int i = 0; i < 256; ++i) data.push_back(static_cast<std::uint8_t>(i));
    const Bytes f = frame(data, mode);
    if (mode == ApiMode::kEscaped) {
      for (std::size_t i = 1; i < f.size(); ++i) EXPECT_NE(f[i], kDelimiter) << i;
    }
    const auto got = parse(f, mode);
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0], data);
  }
}

TEST(XbeeEscape, RandomRoundTripsIncludingEscapedLengthAndChecksum) {
  std::mt19937 rng(7);
  for (int k = 0; k < 500; ++k) {
    Bytes data(1 + rng() % kMaxFrameData);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0x7D + (rng() % 2) * 1 : rng());
    for (ApiMode mode : {ApiMode::kUnescaped, ApiMode::kEscaped}) {
      const auto got = parse(frame(data, mode), mode);
      ASSERT_EQ(got.size(), 1u);
      EXPECT_EQ(got[0], data);
    }
  }
  // A length of 0x11 or 0x13 is itself escaped in mode 2.
  const Bytes d17(0x11, 0x42);
  const Bytes f = frame(d17, ApiMode::kEscaped);
  EXPECT_EQ(f[2], 0x7D);
  EXPECT_EQ(f[3], 0x31);
  EXPECT_EQ(parse(f, ApiMode::kEscaped).at(0), d17);
}

TEST(XbeeParse, BadChecksumIsCountedAndTheNextFrameStillParses) {
  for (ApiMode mode : {ApiMode::kUnescaped, ApiMode::kEscaped}) {
    Bytes bad = frame(wearable_rx(kRx16, {1, 0x03F, 90}), mode);
    bad.back() ^= 0x01;
    Bytes in = bad;
    const Bytes good = frame(wearable_rx(kRx16, {2, 0xFC0, 90}), mode);
    in.insert(in.end(), good.begin(), good.end());
    ParserCounters c;
    const auto f = parse(in, mode, &c);
    EXPECT_EQ(c.bad_checksum, 1u);
    ASSERT_EQ(f.size(), 1u);
    RxFrame rx;
    Payload pl;
    ASSERT_EQ(decode_rx(f[0].data(), f[0].size(), rx), RxKind::kData);
    ASSERT_TRUE(decode_payload(rx.rf, rx.rf_len, pl));
    EXPECT_EQ(pl.seq, 2);
  }
}

TEST(XbeeParse, BadLengthsAreCounted) {
  for (ApiMode mode : {ApiMode::kUnescaped, ApiMode::kEscaped}) {
    ParserCounters c;
    // length 0, then a length beyond the bound (0x0101 = 257), then a good frame
    Bytes in = {0x7E, 0x00, 0x00, 0x7E, 0x01, 0x01, 0x00};
    const Bytes good = frame(wearable_rx(kRx64, {5, 1, 50}), mode);
    in.insert(in.end(), good.begin(), good.end());
    EXPECT_EQ(parse(in, mode, &c).size(), 1u);
    EXPECT_EQ(c.bad_length, 2u);
  }
  Parser tight(ApiMode::kEscaped, 32);
  Collect col;
  const Bytes longer = frame(Bytes(33, 0x01), ApiMode::kEscaped);
  tight.feed(longer.data(), longer.size(), col);
  EXPECT_TRUE(col.frames.empty());
  EXPECT_EQ(tight.counters().bad_length, 1u);
}

TEST(XbeeParse, StrayDelimiterResyncsMode2) {
  // A frame cut short by a stray 7E, then a whole one: the whole one is found.
  const Bytes good = frame(wearable_rx(kZigbeeRx, {9, 0x030, 80}), ApiMode::kEscaped);
  Bytes in(good.begin(), good.begin() + 7);
  in.insert(in.end(), good.begin(), good.end());
  ParserCounters c;
  const auto f = parse(in, ApiMode::kEscaped, &c);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(c.resyncs, 1u);
  EXPECT_EQ(c.bad_checksum, 0u);
}

TEST(XbeeParse, StrayDelimiterResyncsMode1ByRescanning) {
  // In mode 1 the cut-short frame swallows the good one's first bytes as
  // its own data; its checksum fails and the rescan finds the good frame.
  const Bytes good = frame(wearable_rx(kZigbeeRx, {9, 0x030, 80}), ApiMode::kUnescaped);
  Bytes in(good.begin(), good.begin() + 7);
  in.insert(in.end(), good.begin(), good.end());
  const Bytes good2 = frame(wearable_rx(kZigbeeRx, {10, 0x031, 80}), ApiMode::kUnescaped);
  in.insert(in.end(), good2.begin(), good2.end());
  ParserCounters c;
  const auto f = parse(in, ApiMode::kUnescaped, &c);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_GE(c.resyncs, 1u);
  EXPECT_EQ(c.bad_checksum, 1u);
}

TEST(XbeeParse, GarbageBetweenFramesIsSkipped) {
  for (ApiMode mode : {ApiMode::kUnescaped, ApiMode::kEscaped}) {
    Bytes in = {0x00, 0x55, 0xAA, 0x13};
    const Bytes good = frame(wearable_rx(kRx16, {3, 7, 10}), mode);
    in.insert(in.end(), good.begin(), good.end());
    in.insert(in.end(), {0x01, 0x02});
    in.insert(in.end(), good.begin(), good.end());
    ParserCounters c;
    EXPECT_EQ(parse(in, mode, &c).size(), 2u);
    EXPECT_EQ(c.resyncs, 2u);  // two runs of skipped bytes
  }
}

TEST(XbeeParse, BadEscapesMode2) {
  ParserCounters c;
  // 7D 7D, and 7D followed by a byte that needs no escape (0x41 ^ 0x20 = 0x61).
  Bytes in = {0x7E, 0x00, 0x02, 0x7D, 0x7D, 0x7E, 0x00, 0x02, 0x7D, 0x41};
  const Bytes good = frame(wearable_rx(kRx16, {3, 7, 10}), ApiMode::kEscaped);
  in.insert(in.end(), good.begin(), good.end());
  EXPECT_EQ(parse(in, ApiMode::kEscaped, &c).size(), 1u);
  EXPECT_EQ(c.bad_escape, 2u);
}

TEST(XbeeParse, ByteAtATimeEqualsAllAtOnce) {
  Bytes in;
  for (std::uint16_t s = 0; s < 20; ++s) {
    const Bytes f = frame(wearable_rx(kRx16, {s, static_cast<std::uint16_t>(s * 37 & 0xFFF), 99}), ApiMode::kEscaped);
    in.insert(in.end(), f.begin(), f.end());
  }
  Parser p(ApiMode::kEscaped);
  Collect col;
  for (std::uint8_t b : in) p.feed(&b, 1, col);
  EXPECT_EQ(col.frames, parse(in, ApiMode::kEscaped));
  EXPECT_EQ(col.frames.size(), 20u);
}

TEST(XbeeRx, EveryDataFrameTypeCarriesThePayload) {
  for (std::uint8_t api : {kRx64, kRx16, kZigbeeRx}) {
    const Payload in{0xBEEF, 0x0A5C, 77};
    const Bytes d = wearable_rx(api, in);
    RxFrame rx;
    ASSERT_EQ(decode_rx(d.data(), d.size(), rx), RxKind::kData) << int(api);
    Payload out;
    ASSERT_TRUE(decode_payload(rx.rf, rx.rf_len, out));
    EXPECT_EQ(out.seq, in.seq);
    EXPECT_EQ(out.mask, in.mask);
    EXPECT_EQ(out.battery_pct, 77);
  }
}

TEST(XbeeRx, MalformedAndOtherFrames) {
  RxFrame rx;
  const Bytes tx_status = {0x89, 0x01, 0x00};
  EXPECT_EQ(decode_rx(tx_status.data(), tx_status.size(), rx), RxKind::kOther);
  EXPECT_EQ(decode_rx(nullptr, 0, rx), RxKind::kMalformed);
  for (std::uint8_t api : {kRx64, kRx16, kZigbeeRx, kRxIo64, kRxIo16, kZigbeeIo}) {
    const Bytes shortf = {api, 0x00, 0x01};
    EXPECT_EQ(decode_rx(shortf.data(), shortf.size(), rx), RxKind::kMalformed) << int(api);
  }
  // 0x92 with its length one short, one long, two samples, no masks.
  Bytes d92(kDigi92.begin() + 3, kDigi92.end() - 1);
  Bytes x = d92;
  x.pop_back();
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
  x = d92;
  x.push_back(0);
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
  x = d92;
  x[12] = 2;
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
  x = {0x92, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFE, 0x01, 0x01, 0x00, 0x00, 0x00};
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
}

TEST(XbeeRx, Series1IoSamplesTakeTheNewest) {
  // 0x83: src16, RSSI, options, 3 samples, mask DIO0..DIO8 + ADC0, each
  // sample: digital word then one ADC word.
  Bytes d = {0x83, 0x12, 0x34, 40, 0x00, 3, 0x03, 0xFF};
  for (unsigned v : {0x0001u, 0x0002u, 0x01F0u}) d.insert(d.end(), {std::uint8_t(v >> 8), std::uint8_t(v), 0x02, 0x00});
  RxFrame rx;
  ASSERT_EQ(decode_rx(d.data(), d.size(), rx), RxKind::kIoSample);
  EXPECT_EQ(rx.src16, 0x1234);
  EXPECT_EQ(rx.dio_mask, 0x01FF);
  EXPECT_EQ(rx.dio, 0x01F0);
  Bytes x = d;
  x.pop_back();
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
  x = d;
  x[5] = 0;  // zero samples
  EXPECT_EQ(decode_rx(x.data(), x.size(), rx), RxKind::kMalformed);
  // 0x82 with only ADC channels: no digital sample.
  Bytes a = {0x82, 1, 2, 3, 4, 5, 6, 7, 8, 40, 0, 1, 0x02, 0x00, 0x01, 0x23};
  ASSERT_EQ(decode_rx(a.data(), a.size(), rx), RxKind::kIoSample);
  EXPECT_FALSE(rx.has_digital);
}

TEST(XbeePayload, Malformed) {
  Payload p;
  const Bytes ok5 = {0x01, 0x00, 0x05, 0x0F, 0xFF};
  ASSERT_TRUE(decode_payload(ok5.data(), ok5.size(), p));
  EXPECT_EQ(p.battery_pct, kBatteryUnknown);
  EXPECT_EQ(p.mask, 0x0FFF);
  EXPECT_FALSE(decode_payload(ok5.data(), 4, p));                            // short
  const Bytes ver = {0x02, 0x00, 0x05, 0x00, 0x00};
  EXPECT_FALSE(decode_payload(ver.data(), ver.size(), p));                   // version
  const Bytes hi = {0x01, 0x00, 0x05, 0x10, 0x00};
  EXPECT_FALSE(decode_payload(hi.data(), hi.size(), p));                     // mask bit 12
  const Bytes bat = {0x01, 0x00, 0x05, 0x00, 0x00, 101};
  EXPECT_FALSE(decode_payload(bat.data(), bat.size(), p));                   // battery > 100
  const Bytes lng = {0x01, 0x00, 0x05, 0x00, 0x00, 50, 0};
  EXPECT_FALSE(decode_payload(lng.data(), lng.size(), p));                   // long
}

TEST(XbeeSeq, GapsDuplicatesWrapAndRestart) {
  SeqTracker t;
  EXPECT_TRUE(t.accept(65534));
  EXPECT_TRUE(t.accept(65535));
  EXPECT_TRUE(t.accept(1));  // wrap, 0 missing
  EXPECT_EQ(t.gaps, 1u);
  EXPECT_FALSE(t.accept(1));
  EXPECT_EQ(t.duplicates, 1u);
  EXPECT_TRUE(t.accept(5));
  EXPECT_EQ(t.gaps, 4u);
  EXPECT_TRUE(t.accept(0));  // back: the wearable restarted
  EXPECT_EQ(t.restarts, 1u);
  EXPECT_EQ(t.gaps, 4u);
}
