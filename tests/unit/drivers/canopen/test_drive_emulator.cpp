// The drive emulator's SDO server, PDO mapping rules and timing.
#include <gtest/gtest.h>

#include "gpt/canopen/drive_emulator.hpp"

#include <cmath>

using namespace gpt::canopen;

namespace {
struct Drive {
  DriveEmulator d;
  Outbox out;
  Drive() : d(DriveEmulatorConfig{}) { d.poll(0.0, out); }
  std::optional<SdoMessage> sdo(const CanFrame& rq) {
    out.clear();
    d.on_frame(rq, 0.0, out);
    CanFrame f;
    while (out.pop(f))
      if (auto m = decode_sdo(f)) return m;
    return std::nullopt;
  }
  std::uint32_t abort_of(const CanFrame& rq) {
    auto m = sdo(rq);
    return m && m->kind == SdoKind::kAbort ? m->value : 0;
  }
};
}  // namespace

TEST(DriveEmulator, SendsBootUpThenAnswersSdo) {
  DriveEmulator d;
  Outbox out;
  d.poll(0.0, out);
  CanFrame f;
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, heartbeat(1, NmtState::kBootUp));
  EXPECT_EQ(d.nmt_state(), NmtState::kPreOperational);
  EXPECT_EQ(d.state(), cia402::State::kSwitchOnDisabled);
  d.on_frame(sdo_upload(1, 0x1000, 0), 0.0, out);
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, sdo_upload_ok(1, 0x1000, 0, 0x00020192, 4));
}

TEST(DriveEmulator, SdoAbortCodes) {
  Drive t;
  EXPECT_EQ(t.abort_of(sdo_upload(1, 0x2000, 0)), static_cast<std::uint32_t>(kAbortNoObject));
  EXPECT_EQ(t.abort_of(sdo_upload(1, 0x1017, 1)), static_cast<std::uint32_t>(kAbortNoSubindex));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x6041, 0, 0, 2)), static_cast<std::uint32_t>(kAbortReadOnly));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1017, 0, 5, 4)), static_cast<std::uint32_t>(kAbortLengthHigh));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x6075, 0, 5, 2)), static_cast<std::uint32_t>(kAbortLengthLow));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x6060, 0, 3, 1)), static_cast<std::uint32_t>(kAbortRange));
  // Mapping while the PDO is valid, then the rules once it is off.
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 0, 1)), static_cast<std::uint32_t>(kAbortDeviceState));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1800, 1, 0x80000181, 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 1, pdo_map(0x6064, 0, 32), 4)), static_cast<std::uint32_t>(kAbortDeviceState))
      << "entries change only while sub-index 0 is 0";
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 0, 1)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 1, pdo_map(0x1000, 0, 32), 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 1, 1)), static_cast<std::uint32_t>(kAbortNotMappable));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 1, pdo_map(0x6071, 0, 16), 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 1, 1)), static_cast<std::uint32_t>(kAbortNotMappable))
      << "an RPDO object in a TPDO";
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 1, pdo_map(0x6064, 0, 16), 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 1, 1)), static_cast<std::uint32_t>(kAbortNotMappable))
      << "wrong length";
  for (int i = 1; i <= 3; ++i)
    EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, static_cast<std::uint8_t>(i), pdo_map(0x6064, 0, 32), 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 4, pdo_map(0x606C, 0, 32), 4)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 4, 1)), static_cast<std::uint32_t>(kAbortPdoLength));
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1A00, 0, 2, 1)), 0u);
  EXPECT_EQ(t.abort_of(sdo_download(1, 0x1800, 2, 245, 1)), static_cast<std::uint32_t>(kAbortRange));
  // A segmented download initiate is not supported.
  CanFrame seg = sdo_download(1, 0x1008, 0, 0, 4);
  seg.data[0] = 0x21;
  EXPECT_EQ(t.abort_of(seg), static_cast<std::uint32_t>(kAbortCommand));
}

TEST(DriveEmulator, HeartbeatAtTheProducerTime) {
  Drive t;
  ASSERT_TRUE(t.sdo(sdo_download(1, 0x1017, 0, 10, 2)));
  int beats = 0;
  for (int ms = 1; ms <= 100; ++ms) {
    t.out.clear();
    t.d.poll(ms / 1000.0, t.out);
    CanFrame f;
    while (t.out.pop(f))
      if (auto hb = decode_heartbeat(f)) {
        ++beats;
        EXPECT_EQ(hb->state, NmtState::kPreOperational);
      }
  }
  EXPECT_GE(beats, 9);
  EXPECT_LE(beats, 10);
}

TEST(DriveEmulator, ShortRpdoIsNotProcessed) {
  Drive t;
  t.d.on_frame(nmt(NmtCommand::kStart, 1), 0.0, t.out);
  ASSERT_EQ(t.d.nmt_state(), NmtState::kOperational);
  t.out.clear();
  CanFrame r;
  r.id = 0x201;
  r.dlc = 2;  // mapping needs 4 bytes
  t.d.on_frame(r, 0.0, t.out);
  CanFrame f;
  ASSERT_TRUE(t.out.pop(f));
  const auto e = decode_emcy(f);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->code, 0x8210);
  EXPECT_EQ(t.d.rpdos(), 0u);
}

TEST(DriveEmulator, StoppedNodeAnswersOnlyNmt) {
  Drive t;
  t.d.on_frame(nmt(NmtCommand::kStop, 0), 0.0, t.out);  // broadcast
  EXPECT_EQ(t.d.nmt_state(), NmtState::kStopped);
  EXPECT_FALSE(t.sdo(sdo_upload(1, 0x1000, 0)));
  t.d.on_frame(nmt(NmtCommand::kEnterPreOperational, 1), 0.0, t.out);
  EXPECT_TRUE(t.sdo(sdo_upload(1, 0x1000, 0)));
  t.d.on_frame(nmt(NmtCommand::kStart, 2), 0.0, t.out);  // another node
  EXPECT_EQ(t.d.nmt_state(), NmtState::kPreOperational);
}

TEST(DriveEmulator, ResetCommunicationRestoresDefaultsAndBootsAgain) {
  Drive t;
  ASSERT_TRUE(t.sdo(sdo_download(1, 0x1017, 0, 77, 2)));
  EXPECT_EQ(*t.d.object(0x1017, 0), 77u);
  t.d.on_frame(nmt(NmtCommand::kResetCommunication, 1), 0.0, t.out);
  t.out.clear();
  t.d.poll(0.001, t.out);
  CanFrame f;
  ASSERT_TRUE(t.out.pop(f));
  EXPECT_EQ(f, heartbeat(1, NmtState::kBootUp));
  EXPECT_EQ(*t.d.object(0x1017, 0), 0u);
}

TEST(DriveMount, ShaftToIncrementsAndCurrentBack) {
  DriveMount m;  // 4000 counts/rev, same direction
  EXPECT_EQ(m.position(2 * 3.141592653589793), 4000);
  EXPECT_EQ(m.velocity(-3.141592653589793), -2000);
  EXPECT_EQ(m.position(std::nan("")), 0);
  // 2^31 counts and beyond wrap like the drive's 32-bit counter.
  EXPECT_EQ(m.position(2147483648.0 / 4000 * 2 * 3.141592653589793), static_cast<std::int32_t>(-2147483647 - 1));
  DriveMount rev{8000, -1};
  EXPECT_EQ(rev.position(3.141592653589793), -4000);
  DriveEmulator d;
  EXPECT_EQ(rev.motor_current_A(d), 0.0);  // not enabled: no current
}

// CiA 402 cyclic synchronous torque with a synchronous RPDO (0x1400:02 = 1,
// as gptd's master configures it): a received RPDO is held until the next
// SYNC; the torque the power stage applies changes only at the SYNC.
TEST(DriveEmulator, SynchronousRpdoTakesEffectAtTheNextSync) {
  Drive t;
  auto ok = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    const auto m = t.sdo(sdo_download(1, index, sub, v, size));
    return m && m->kind != SdoKind::kAbort;
  };
  ASSERT_TRUE(ok(0x6060, 0, 10, 1));  // cyclic synchronous torque
  ASSERT_TRUE(ok(0x1400, 2, 1, 1));   // RPDO1 synchronous, every SYNC
  t.d.on_frame(nmt(NmtCommand::kStart, 1), 0.0, t.out);
  ASSERT_EQ(t.d.nmt_state(), NmtState::kOperational);
  for (std::uint32_t cw : {0x06u, 0x07u, 0x0Fu}) ASSERT_TRUE(ok(0x6040, 0, cw, 2));  // shutdown, switch on, enable
  ASSERT_EQ(t.d.state(), cia402::State::kOperationEnabled);
  ASSERT_EQ(t.d.torque_permille(), 0);

  auto rpdo = [](std::int16_t torque) {
    CanFrame r;
    r.id = 0x201;
    r.dlc = 4;
    const auto tq = static_cast<std::uint16_t>(torque);
    r.data = {0x0F, 0x00, static_cast<std::uint8_t>(tq & 0xFF), static_cast<std::uint8_t>(tq >> 8), 0, 0, 0, 0};
    return r;
  };
  t.d.on_frame(rpdo(200), 0.001, t.out);
  EXPECT_EQ(t.d.rpdos(), 1u);
  EXPECT_EQ(t.d.torque_permille(), 0) << "an RPDO without a SYNC must not change the applied torque";
  t.d.poll(0.0015, t.out);
  EXPECT_EQ(t.d.torque_permille(), 0);
  t.d.on_frame(sync_frame(), 0.002, t.out);
  EXPECT_EQ(t.d.torque_permille(), 200) << "the SYNC applies the held RPDO";
  // The next one likewise: held, then applied; only the newest before a SYNC counts.
  t.d.on_frame(rpdo(-300), 0.003, t.out);
  t.d.on_frame(rpdo(350), 0.0035, t.out);
  EXPECT_EQ(t.d.torque_permille(), 200);
  t.d.on_frame(sync_frame(), 0.004, t.out);
  EXPECT_EQ(t.d.torque_permille(), 350);
  // A SYNC with nothing new keeps the torque.
  t.d.on_frame(sync_frame(), 0.006, t.out);
  EXPECT_EQ(t.d.torque_permille(), 350);

  // Asynchronous (type 255, the reset value): applied on receipt.
  Drive a;
  auto aok = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t v, std::uint8_t size) {
    const auto m = a.sdo(sdo_download(1, index, sub, v, size));
    return m && m->kind != SdoKind::kAbort;
  };
  ASSERT_TRUE(aok(0x6060, 0, 10, 1));
  a.d.on_frame(nmt(NmtCommand::kStart, 1), 0.0, a.out);
  for (std::uint32_t cw : {0x06u, 0x07u, 0x0Fu}) ASSERT_TRUE(aok(0x6040, 0, cw, 2));
  a.d.on_frame(rpdo(200), 0.001, a.out);
  EXPECT_EQ(a.d.torque_permille(), 200);
}
