// CiA 301 codecs against hand-built frames.
#include <gtest/gtest.h>

#include <cstring>

#include "gpt/canopen/cia301.hpp"

using namespace gpt::canopen;

namespace {
CanFrame frame(std::uint32_t id, std::initializer_list<int> bytes) {
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (int b : bytes) f.data[i++] = static_cast<std::uint8_t>(b);
  return f;
}
}  // namespace

TEST(Cia301, NmtFramesAreIdZeroWithCommandAndNode) {
  EXPECT_EQ(nmt(NmtCommand::kStart, 5), frame(0x000, {0x01, 0x05}));
  EXPECT_EQ(nmt(NmtCommand::kStop, 5), frame(0x000, {0x02, 0x05}));
  EXPECT_EQ(nmt(NmtCommand::kEnterPreOperational, 0), frame(0x000, {0x80, 0x00}));
  EXPECT_EQ(nmt(NmtCommand::kResetNode, 127), frame(0x000, {0x81, 0x7F}));
  EXPECT_EQ(nmt(NmtCommand::kResetCommunication, 1), frame(0x000, {0x82, 0x01}));
  const auto m = decode_nmt(frame(0x000, {0x01, 0x05}));
  ASSERT_TRUE(m);
  EXPECT_EQ(m->command, NmtCommand::kStart);
  EXPECT_EQ(m->node, 5);
  EXPECT_FALSE(decode_nmt(frame(0x000, {0x03, 0x05})));        // no such command
  EXPECT_FALSE(decode_nmt(frame(0x000, {0x01, 0x80})));        // node 128
  EXPECT_FALSE(decode_nmt(frame(0x000, {0x01})));              // short
  EXPECT_FALSE(decode_nmt(frame(0x001, {0x01, 0x05})));        // not NMT
}

TEST(Cia301, SyncAndHeartbeat) {
  EXPECT_EQ(sync_frame(), frame(0x080, {}));
  EXPECT_TRUE(is_sync(frame(0x080, {})));
  EXPECT_TRUE(is_sync(frame(0x080, {0x07})));  // with the optional counter
  EXPECT_FALSE(is_sync(frame(0x080, {1, 2})));
  EXPECT_EQ(heartbeat(3, NmtState::kOperational), frame(0x703, {0x05}));
  const auto hb = decode_heartbeat(frame(0x70A, {0x7F}));
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->node, 10);
  EXPECT_EQ(hb->state, NmtState::kPreOperational);
  const auto boot = decode_heartbeat(frame(0x701, {0x00}));
  ASSERT_TRUE(boot);
  EXPECT_EQ(boot->state, NmtState::kBootUp);
  EXPECT_TRUE(decode_heartbeat(frame(0x701, {0x85})));   // node-guarding toggle bit masked
  EXPECT_FALSE(decode_heartbeat(frame(0x701, {0x06})));  // no such state
  EXPECT_FALSE(decode_heartbeat(frame(0x700, {0x05})));  // node 0
  EXPECT_FALSE(decode_heartbeat(frame(0x701, {0x05, 0x00})));
}

TEST(Cia301, EmcyDecodesCodeRegisterAndText) {
  // Node 2 reports 0x2310 continuous over-current, error register 0x03.
  const auto e = decode_emcy(frame(0x082, {0x10, 0x23, 0x03, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE}));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->node, 2);
  EXPECT_EQ(e->code, 0x2310);
  EXPECT_EQ(e->error_register, 0x03);
  EXPECT_EQ(e->vendor[0], 0xAA);
  EXPECT_EQ(e->vendor[4], 0xEE);
  EXPECT_STREQ(emcy_text(0x2310), "continuous over-current");
  EXPECT_STREQ(emcy_text(0x8250), "RPDO timeout");
  EXPECT_STREQ(emcy_text(0x8130), "life guard or heartbeat error");
  EXPECT_STREQ(emcy_text(0x0000), "error reset or no error");
  EXPECT_STREQ(emcy_text(0x4281), "device temperature");  // by class
  EXPECT_STREQ(emcy_text(0x3999), "voltage");              // by nibble
  EXPECT_STREQ(emcy_text(0x0123), "unknown error code");
  EXPECT_EQ(emcy(*e), frame(0x082, {0x10, 0x23, 0x03, 0xAA, 0xBB, 0xCC, 0xDD, 0xEE}));
  EXPECT_FALSE(decode_emcy(frame(0x082, {0x10, 0x23, 0x03})));  // DLC must be 8
  EXPECT_FALSE(decode_emcy(frame(0x080, {0, 0, 0, 0, 0, 0, 0, 0})));  // that is SYNC
}

TEST(Cia301, SdoExpeditedDownloadRequestBytes) {
  // Write 0x6060:00 = 10 (1 byte): ccs 1, n = 3, e = 1, s = 1 -> 0x2F.
  EXPECT_EQ(sdo_download(1, 0x6060, 0, 10, 1), frame(0x601, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0}));
  // 0x1017:00 = 100 ms (2 bytes) -> 0x2B.
  EXPECT_EQ(sdo_download(1, 0x1017, 0, 100, 2), frame(0x601, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}));
  // 0x1600:01 = 0x60400010 (4 bytes) -> 0x23.
  EXPECT_EQ(sdo_download(4, 0x1600, 1, 0x60400010, 4),
            frame(0x604, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}));
  // 3 bytes -> 0x27; only three bytes of the value go out.
  EXPECT_EQ(sdo_download(1, 0x2000, 2, 0xFFABCDEF, 3), frame(0x601, {0x27, 0x00, 0x20, 0x02, 0xEF, 0xCD, 0xAB, 0}));
  EXPECT_EQ(sdo_upload(1, 0x1000, 0), frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
}

TEST(Cia301, SdoResponsesDecode) {
  auto up = decode_sdo(frame(0x581, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  ASSERT_TRUE(up);
  EXPECT_EQ(up->kind, SdoKind::kUploadResponse);
  EXPECT_EQ(up->node, 1);
  EXPECT_EQ(up->index, 0x1000);
  EXPECT_EQ(up->value, 0x00020192u);
  EXPECT_EQ(up->size, 4);
  auto up2 = decode_sdo(frame(0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0xFF, 0xFF}));
  ASSERT_TRUE(up2);
  EXPECT_EQ(up2->size, 2);
  EXPECT_EQ(up2->value, 0x0237u);  // bytes beyond the size are not data
  auto dn = decode_sdo(frame(0x585, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  ASSERT_TRUE(dn);
  EXPECT_EQ(dn->kind, SdoKind::kDownloadResponse);
  EXPECT_EQ(dn->node, 5);
  EXPECT_EQ(dn->index, 0x1017);
  auto ab = decode_sdo(frame(0x581, {0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06}));
  ASSERT_TRUE(ab);
  EXPECT_EQ(ab->kind, SdoKind::kAbort);
  EXPECT_EQ(ab->value, 0x06020000u);
  EXPECT_STREQ(sdo_abort_text(ab->value), "object does not exist in the object dictionary");
  EXPECT_STREQ(sdo_abort_text(0x12345678), "unknown abort code");
  // A segmented upload response is valid SDO but not supported here.
  auto seg = decode_sdo(frame(0x581, {0x41, 0x08, 0x10, 0x00, 0x20, 0, 0, 0}));
  ASSERT_TRUE(seg);
  EXPECT_EQ(seg->kind, SdoKind::kUnsupported);
  EXPECT_FALSE(decode_sdo(frame(0x581, {0x60, 0x17, 0x10})));  // DLC 3
  EXPECT_FALSE(decode_sdo(frame(0x580, {0x60, 0, 0, 0, 0, 0, 0, 0})));  // node 0
}

TEST(Cia301, SdoRequestsDecodeOnServerSide) {
  auto rq = decode_sdo(sdo_download(9, 0x6071, 0, 0xFF38, 2));
  ASSERT_TRUE(rq);
  EXPECT_EQ(rq->kind, SdoKind::kDownloadRequest);
  EXPECT_EQ(rq->node, 9);
  EXPECT_EQ(rq->value, 0xFF38u);
  EXPECT_EQ(rq->size, 2);
  auto ab = decode_sdo(sdo_abort(9, 0x1000, 0, kAbortTimeout, true));
  ASSERT_TRUE(ab);
  EXPECT_EQ(ab->kind, SdoKind::kAbort);
  EXPECT_EQ(ab->value, static_cast<std::uint32_t>(kAbortTimeout));
  EXPECT_EQ(sdo_abort(9, 0x1000, 0, kAbortTimeout, true).id, 0x609u);
  EXPECT_EQ(sdo_abort(9, 0x1000, 0, kAbortTimeout, false).id, 0x589u);
}

TEST(Cia301, PdoMappingEntries) {
  EXPECT_EQ(pdo_map(0x6040, 0, 16), 0x60400010u);
  EXPECT_EQ(pdo_map(0x6064, 0, 32), 0x60640020u);
  EXPECT_EQ(pdo_map(0x2001, 3, 8), 0x20010308u);
}

TEST(Cia301, FrameValidity) {
  CanFrame f;
  f.id = 0x7FF;
  EXPECT_TRUE(valid(f));
  f.id = 0x800;
  EXPECT_FALSE(valid(f));
  f.extended = true;
  EXPECT_TRUE(valid(f));
  f.id = 0x20000000;
  EXPECT_FALSE(valid(f));
  f.id = 1;
  f.dlc = 9;
  EXPECT_FALSE(valid(f));
}
