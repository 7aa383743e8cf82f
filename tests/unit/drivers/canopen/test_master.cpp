// The master against the drive emulator: bring-up, torque, faults,
// heartbeat loss, SDO abort and timeout, the drive's own RPDO deadline.
#include <gtest/gtest.h>

#include <algorithm>

#include "bus.hpp"

using namespace gpt::canopen;
using gpt::canopen::test::Bus;

namespace {
MasterConfig mcfg() {
  MasterConfig c;
  c.node = 3;
  c.heartbeat_ms = 20;
  c.heartbeat_timeout_s = 0.1;
  c.rpdo_deadline_ms = 50;
  c.rated_current_mA = 3940;
  return c;
}
DriveEmulatorConfig dcfg() {
  DriveEmulatorConfig c;
  c.node = 3;
  return c;
}
bool saw_emcy(const Bus& b, std::uint16_t code) {
  return std::any_of(b.to_master.begin(), b.to_master.end(), [&](const CanFrame& f) {
    const auto e = decode_emcy(f);
    return e && e->code == code;
  });
}
void bring_up(Bus& b) {
  b.start();
  ASSERT_TRUE(b.run_until([&] { return b.master.phase() == Phase::kReady; }, 500))
      << to_string(b.master.phase()) << " " << to_string(b.master.fault());
}
void enable(Bus& b) {
  b.master.set_enable(true);
  ASSERT_TRUE(b.run_until([&] { return b.master.phase() == Phase::kEnabled; }, 100)) << to_string(b.master.phase());
}
}  // namespace

TEST(CanopenMaster, BringsTheDriveUpConfiguredAndSwitchedOn) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  EXPECT_EQ(b.drive.nmt_state(), NmtState::kOperational);
  EXPECT_EQ(b.drive.state(), cia402::State::kSwitchedOn);
  EXPECT_EQ(b.master.drive_state(), cia402::State::kSwitchedOn);
  EXPECT_EQ(*b.drive.object(0x6060, 0), 10u);  // cyclic synchronous torque
  EXPECT_EQ(*b.drive.object(0x1017, 0), 20u);
  EXPECT_EQ(*b.drive.object(0x1400, 5), 50u);
  EXPECT_EQ(*b.drive.object(0x1600, 0), 2u);
  EXPECT_EQ(*b.drive.object(0x1600, 2), 0x60710010u);
  EXPECT_EQ(*b.drive.object(0x1A00, 1), 0x60410010u);
  EXPECT_EQ(*b.drive.object(0x1A00, 2), 0x60640020u);
  EXPECT_EQ(*b.drive.object(0x1A01, 1), 0x606C0020u);
  EXPECT_EQ(*b.drive.object(0x1801, 1), 0x283u);  // enabled, node 3
  EXPECT_EQ(*b.drive.object(0x6075, 0), 3940u);
  EXPECT_EQ(b.drive.torque_permille(), 0);
}

TEST(CanopenMaster, TorqueFlowsOnlyInOperationEnabledAndFeedbackComesBack) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  b.master.set_target_torque(250);
  for (int i = 0; i < 20; ++i) b.step();
  EXPECT_EQ(b.drive.torque_permille(), 0);  // not enabled yet
  EXPECT_EQ(b.master.torque_sent(), 0);
  enable(b);
  b.drive.set_feedback(-123456, 4000);
  b.step();
  b.step();
  EXPECT_EQ(b.drive.state(), cia402::State::kOperationEnabled);
  EXPECT_EQ(b.drive.torque_permille(), 250);
  EXPECT_NEAR(b.drive.current_A(), 0.25 * 3.94, 1e-9);
  EXPECT_EQ(b.master.feedback().position, -123456);
  EXPECT_EQ(b.master.feedback().velocity, 4000);
  b.master.set_target_torque(-1200);  // beyond 0x6072 = 100 %: the drive clamps
  b.step();
  b.step();
  EXPECT_EQ(b.drive.torque_permille(), -1000);
  // Disable: back to Switched on, no torque.
  b.master.set_enable(false);
  ASSERT_TRUE(b.run_until([&] { return b.master.phase() == Phase::kReady; }, 100));
  EXPECT_EQ(b.drive.state(), cia402::State::kSwitchedOn);
  EXPECT_EQ(b.drive.torque_permille(), 0);
}

TEST(CanopenMaster, ResetsADriveFoundInFault) {
  Bus b(mcfg(), dcfg());
  Outbox junk;
  b.drive.poll(0.0, junk);
  b.drive.inject_fault(0x2310, junk);
  ASSERT_EQ(b.drive.state(), cia402::State::kFault);
  bring_up(b);
  EXPECT_EQ(b.drive.state(), cia402::State::kSwitchedOn);
  EXPECT_TRUE(saw_emcy(b, 0x0000));  // the drive's error reset
  EXPECT_FALSE(b.master.faulted());
}

TEST(CanopenMaster, HeartbeatLossIsAFaultAndTheDriveStopsByItself) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  enable(b);
  b.master.set_target_torque(300);
  b.step();
  b.step();
  ASSERT_EQ(b.drive.torque_permille(), 300);
  b.cut = true;  // unplugged
  const double cut_at = b.t_s;
  ASSERT_TRUE(b.run_until([&] { return b.master.faulted(); }, 500));
  EXPECT_EQ(b.master.fault(), MasterFault::kHeartbeatLost);
  // 0.1 s after the last heartbeat, which came at most 20 ms before the cut.
  EXPECT_GT(b.t_s - cut_at, 0.1 - 0.020 - 0.002);
  EXPECT_LT(b.t_s - cut_at, 0.1 + 0.003);
  // The drive lost its RPDOs: it took the torque away after its 50 ms deadline.
  EXPECT_EQ(b.drive.torque_permille(), 0);
  EXPECT_EQ(b.drive.state(), cia402::State::kFault);
  EXPECT_EQ(b.drive.rpdo_timeouts(), 1u);
  EXPECT_EQ(b.master.torque_sent(), 0);
  EXPECT_EQ(b.master.controlword(), cia402::kCwDisableVoltage);
}

TEST(CanopenMaster, DriveEmulatorDisablesTorqueWhenCommandsStop) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  enable(b);
  b.master.set_target_torque(400);
  b.step();
  b.step();
  ASSERT_EQ(b.drive.torque_permille(), 400);
  b.master_quiet = true;  // the master's thread stalls; the bus still works
  for (int i = 0; i < 45; ++i) b.step();
  EXPECT_EQ(b.drive.torque_permille(), 400) << "not before the 50 ms deadline";
  for (int i = 0; i < 10; ++i) b.step();
  EXPECT_EQ(b.drive.torque_permille(), 0);
  EXPECT_EQ(b.drive.state(), cia402::State::kFault);
  EXPECT_TRUE(saw_emcy(b, 0x8250));
  EXPECT_TRUE(b.master.faulted());  // it heard the EMCY (or the statusword)
}

TEST(CanopenMaster, EmcyWhileRunningIsAFaultWithItsCode) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  enable(b);
  Outbox d;
  b.drive.inject_fault(0x2310, d);
  b.deliver_to_master(d);
  EXPECT_TRUE(b.master.faulted());
  EXPECT_EQ(b.master.fault(), MasterFault::kEmcy);
  EXPECT_EQ(b.master.last_emcy().code, 0x2310);
  EXPECT_EQ(b.master.last_emcy().error_register & 0x03, 0x03);  // generic + current
  EXPECT_EQ(b.master.emcy_count(), 1u);
  EXPECT_STREQ(emcy_text(b.master.last_emcy().code), "continuous over-current");
}

TEST(CanopenMaster, DriveResetWhileRunningIsAFault) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  enable(b);
  b.drive.power_cycle();
  ASSERT_TRUE(b.run_until([&] { return b.master.faulted(); }, 200));
  EXPECT_EQ(b.master.fault(), MasterFault::kNmtState);  // the boot-up message
}

TEST(CanopenMaster, SdoAbortNamesTheObject) {
  MasterConfig c = mcfg();
  Master m(c);
  Outbox out;
  m.start(0.0, out);
  CanFrame f;
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, nmt(NmtCommand::kEnterPreOperational, 3));
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, sdo_upload(3, 0x1000, 0));
  m.on_frame(sdo_upload_ok(3, 0x1000, 0, 0x00020192, 4), 0.001, out);
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, sdo_download(3, 0x1017, 0, 20, 2));
  // An answer for another object is no answer.
  m.on_frame(sdo_download_ok(3, 0x6060, 0), 0.002, out);
  EXPECT_FALSE(m.faulted());
  EXPECT_EQ(m.bad_frames(), 1u);
  m.on_frame(sdo_abort(3, 0x1017, 0, kAbortReadOnly, false), 0.003, out);
  EXPECT_TRUE(m.faulted());
  EXPECT_EQ(m.fault(), MasterFault::kSdoAbort);
  EXPECT_EQ(m.fault_index(), 0x1017);
  EXPECT_EQ(m.fault_code(), static_cast<std::uint32_t>(kAbortReadOnly));
}

TEST(CanopenMaster, SdoTimeoutWhenNobodyAnswers) {
  MasterConfig c = mcfg();
  Master m(c);
  Outbox out;
  m.start(0.0, out);
  out.clear();
  m.poll(0.09, out);
  EXPECT_FALSE(m.faulted());
  m.poll(0.11, out);
  EXPECT_TRUE(m.faulted());
  EXPECT_EQ(m.fault(), MasterFault::kSdoTimeout);
  EXPECT_EQ(m.fault_index(), 0x1000);
  CanFrame f;
  ASSERT_TRUE(out.pop(f));
  EXPECT_EQ(f, sdo_abort(3, 0x1000, 0, kAbortTimeout, true));
}

TEST(CanopenMaster, RefusesADeviceThatIsNotADrive) {
  DriveEmulatorConfig d = dcfg();
  d.device_type = 0x00000191;  // CiA 401 I/O module
  Bus b(mcfg(), d);
  b.start();
  b.run_until([&] { return b.master.faulted(); }, 50);
  EXPECT_EQ(b.master.fault(), MasterFault::kNotADrive);
  EXPECT_EQ(b.master.fault_code(), 0x00000191u);
}

TEST(CanopenMaster, LostProcessDataIsAFaultEvenWithHeartbeats) {
  Bus b(mcfg(), dcfg());
  bring_up(b);
  enable(b);
  b.drop_tpdo = true;
  ASSERT_TRUE(b.run_until([&] { return b.master.faulted(); }, 300));
  EXPECT_EQ(b.master.fault(), MasterFault::kPdoLost);
  EXPECT_GT(b.master.heartbeats(), 0u);
}
