// The transports and the "canopen" device against real file descriptors:
// slcan over a pseudo-terminal with the emulated adapter and drive on the
// other side (unplug and replug included), SocketCAN where the kernel has it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "gpt/canopen/canopen_device.hpp"
#include "gpt/canopen/slcan_pty_drive.hpp"
#include "gpt/canopen/slcan_transport.hpp"
#include "gpt/canopen/socketcan.hpp"
#include "gpt/drivers/mock_device.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/serial/pty.hpp"

using namespace gpt;
using namespace gpt::canopen;
using namespace std::chrono_literals;

namespace {

double mono_s() { return static_cast<double>(rt::monotonic_ns()) * 1e-9; }

std::filesystem::path test_dir() {
  return std::filesystem::temp_directory_path() / ("gpt-can-test-" + std::to_string(::getpid()));
}

std::string link_path(const char* what) {
  std::filesystem::create_directories(test_dir());
  return (test_dir() / what).string();
}

/// Removes the links' directory after the last test.
class CleanUp : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(test_dir(), ec);
  }
};
const auto* const kCleanUp = ::testing::AddGlobalTestEnvironment(new CleanUp);

/// The emulated drive on a pty, served by its own thread every 0.5 ms.
class PeerDrive {
 public:
  explicit PeerDrive(const std::string& link, DriveEmulatorConfig c = {}) : d_(c) {
    if (!d_.open(link)) throw std::runtime_error(d_.error());
    th_ = std::thread([this] {
      while (!stop_) {
        {
          std::lock_guard<std::mutex> g(m_);
          d_.serve(mono_s());
        }
        std::this_thread::sleep_for(500us);
      }
    });
  }
  ~PeerDrive() {
    stop_ = true;
    th_.join();
  }
  template <typename F>
  auto with(F f) {
    std::lock_guard<std::mutex> g(m_);
    return f(d_);
  }

 private:
  SlcanPtyDrive d_;
  std::mutex m_;
  std::atomic<bool> stop_{false};
  std::thread th_;
};

template <typename P>
bool eventually(P pred, double timeout_s) {
  const double until = mono_s() + timeout_s;
  while (mono_s() < until) {
    if (pred()) return true;
    std::this_thread::sleep_for(1ms);
  }
  return pred();
}

CanopenConfig device_config(const std::string& port) {
  CanopenConfig c;
  c.name = "drive";
  c.port = port;
  c.node = 1;
  c.sync_period_s = 0.002;
  c.heartbeat_period_s = 0.02;
  c.heartbeat_timeout_s = 0.3;  // 15 heartbeat periods: the peer drive is a thread of a loaded test machine
  c.rpdo_deadline_s = 0.05;
  c.sdo_timeout_s = 0.5;  // configuration answers come from the same loaded peer thread
  c.encoder = true;
  return c;
}

}  // namespace

TEST(SlcanTransport, OpensTheChannelAndExchangesFrames) {
  const std::string link = link_path("can-a");
  PeerDrive peer(link);
  SlcanConfig sc;
  sc.path = link;
  sc.bitrate = 1000000;
  SlcanTransport t(sc);
  ASSERT_EQ(t.open(), LinkStatus::kOk) << t.error();
  EXPECT_TRUE(peer.with([](SlcanPtyDrive& d) { return d.adapter().is_open(); }));
  EXPECT_EQ(peer.with([](SlcanPtyDrive& d) { return d.adapter().bitrate_code(); }), 8);
  ASSERT_EQ(t.send(sdo_upload(1, 0x1000, 0), 0.1), LinkStatus::kOk);
  CanFrame f;
  bool answered = false;
  for (int i = 0; i < 20 && !answered; ++i) {
    if (t.receive(f, 0.05) != LinkStatus::kOk) continue;
    answered = f == sdo_upload_ok(1, 0x1000, 0, 0x00020192, 4);
  }
  EXPECT_TRUE(answered);
  t.close();
  EXPECT_TRUE(eventually([&] { return !peer.with([](SlcanPtyDrive& d) { return d.adapter().is_open(); }); }, 1.0))
      << "close() sends C";
}

TEST(SlcanTransport, SilentLineFailsNamingTheCommand) {
  const std::string link = link_path("can-silent");
  serial::PtyMaster pty;
  ASSERT_TRUE(pty.open(link)) << pty.error();
  SlcanConfig sc;
  sc.path = link;
  sc.answer_timeout_s = 0.1;
  SlcanTransport t(sc);
  EXPECT_EQ(t.open(), LinkStatus::kTimeout);
  EXPECT_NE(t.error().find("no answer to 'S6'"), std::string::npos) << t.error();
  EXPECT_FALSE(t.is_open());
}

TEST(SlcanTransport, MissingPortIsAnError) {
  SlcanConfig sc;
  sc.path = link_path("no-such-adapter");
  SlcanTransport t(sc);
  EXPECT_NE(t.open(), LinkStatus::kOk);
  EXPECT_NE(t.error().find("no-such-adapter"), std::string::npos) << t.error();
}

TEST(SlcanTransport, MalformedInputIsCountedAndSkipped) {
  const std::string link = link_path("can-noise");
  serial::PtyMaster pty;
  ASSERT_TRUE(pty.open(link)) << pty.error();
  std::atomic<bool> stop{false};
  // A minimal adapter: CR to every command, then noise, then one good frame.
  std::thread peer([&] {
    std::uint8_t buf[256];
    int crs = 0;
    while (!stop && crs < 3) {
      const auto r = pty.read(buf, sizeof buf);
      for (std::size_t i = 0; r.status == serial::IoStatus::kOk && i < r.bytes; ++i)
        if (buf[i] == '\r') {
          ++crs;
          const std::uint8_t cr = '\r';
          pty.write(&cr, 1);
        }
      std::this_thread::sleep_for(1ms);
    }
    const std::string noise = "t12\rxyz\r\a" + std::string(50, 'Q') + "\rz\rt70110\rt701105\r";
    pty.write(reinterpret_cast<const std::uint8_t*>(noise.data()), noise.size());
  });
  SlcanConfig sc;
  sc.path = link;
  SlcanTransport t(sc);
  ASSERT_EQ(t.open(), LinkStatus::kOk) << t.error();
  CanFrame f;
  LinkStatus s = LinkStatus::kTimeout;
  for (int i = 0; i < 20 && s != LinkStatus::kOk; ++i) s = t.receive(f, 0.05);
  stop = true;
  peer.join();
  ASSERT_EQ(s, LinkStatus::kOk);
  EXPECT_EQ(f, heartbeat(1, NmtState::kOperational));
  EXPECT_EQ(t.bad_frames(), 4u);  // t12, xyz, the overlong line, t70110
  EXPECT_EQ(t.adapter_errors(), 1u);
}

TEST(CanopenDevice, DrivesTheMotorOverSlcanAndReadsTheEncoder) {
  const std::string link = link_path("can-b");
  PeerDrive peer(link);
  CanopenDevice dev(device_config(link));
  ASSERT_EQ(dev.configure(), BackendStatus::kOk) << dev.last_error_text();
  EXPECT_EQ(peer.with([](SlcanPtyDrive& d) { return d.drive().state(); }), cia402::State::kSwitchedOn);
  ASSERT_EQ(dev.activate(), BackendStatus::kOk) << dev.last_error_text();
  peer.with([](SlcanPtyDrive& d) {
    d.drive().set_feedback(-2000, 0);
    return 0;
  });
  ActuatorCommand cmd;
  cmd.motor_current_A = 1.0;
  ASSERT_EQ(dev.write(cmd), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }) > 0.9; }, 1.0));
  EXPECT_NEAR(peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }), 254 / 1000.0 * 3.94, 1e-9);
  SensorFrame sf;
  EXPECT_TRUE(eventually(
      [&] {
        EXPECT_EQ(dev.read(mono_s(), sf), BackendStatus::kOk);
        return sf.encoder_counts == -2000;
      },
      1.0));
  EXPECT_GE(sf.encoder_stamp_s, 0.0);
  EXPECT_GT(dev.counters().frames, 10u);
  EXPECT_EQ(dev.counters().bad_frames, 0u);
  ASSERT_EQ(dev.deactivate(), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }) == 0.0; }, 1.0));
  // The torque goes to 0 before the NMT and CiA 402 steps down reach the drive
  // (separate frames over the adapter): wait for each.
  EXPECT_TRUE(eventually(
      [&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().nmt_state(); }) == NmtState::kPreOperational; }, 1.0));
  EXPECT_TRUE(eventually(
      [&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().state(); }) == cia402::State::kReadyToSwitchOn; },
      1.0));
}

TEST(CanopenDevice, UnplugIsAFaultOutputsGoSafeAndReplugRecovers) {
  const std::string link = link_path("can-c");
  PeerDrive peer(link);
  std::vector<std::unique_ptr<Device>> v;
  auto dev_owned = std::make_unique<CanopenDevice>(device_config(link));
  CanopenDevice& dev = *dev_owned;
  v.push_back(std::move(dev_owned));
  drivers::MockConfig mc;
  mc.name = "brake";
  mc.provides = kProvidesBrake;
  v.push_back(std::make_unique<drivers::MockDevice>(mc));
  DeviceSet set(std::move(v));
  set.min_backoff_s = 0.05;
  set.max_backoff_s = 0.2;
  std::size_t which = 99;
  ASSERT_EQ(set.start(&which), BackendStatus::kOk) << which << " " << dev.last_error_text();
  ActuatorCommand cmd;
  cmd.motor_current_A = 2.0;
  SensorFrame sf;
  ASSERT_EQ(set.write(cmd), BackendStatus::kOk);
  ASSERT_TRUE(eventually([&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }) > 1.9; }, 1.0));

  // Unplug: the adapter's line hangs up.
  peer.with([](SlcanPtyDrive& d) {
    d.close();
    return 0;
  });
  const double t0 = mono_s();
  ASSERT_TRUE(eventually(
      [&] {
        (void)set.read(mono_s(), sf);
        return dev.state() == LifecycleState::kError;
      },
      1.0));
  EXPECT_LT(mono_s() - t0, 0.5);
  EXPECT_NE(sf.backend_flags & kBackendDeviceFault, 0u);
  EXPECT_TRUE(dev.last_error() == BackendStatus::kDisconnected || dev.last_error() == BackendStatus::kTimeout)
      << to_string(dev.last_error());
  // The drive, left without RPDOs, removed its torque itself.
  EXPECT_TRUE(eventually([&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }) == 0.0; }, 0.5));
  EXPECT_EQ(peer.with([](SlcanPtyDrive& d) { return d.drive().state(); }), cia402::State::kFault);

  // While unplugged, recovery attempts fail and back off.
  set.set_consent(true);
  for (int i = 0; i < 5; ++i) {
    set.service(mono_s());
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_NE(dev.state(), LifecycleState::kActive);

  // Replug: the next attempt brings the drive up again (its fault reset).
  peer.with([&](SlcanPtyDrive& d) { return d.open(link); });
  ASSERT_TRUE(eventually(
      [&] {
        set.service(mono_s());
        return dev.state() == LifecycleState::kActive;
      },
      5.0))
      << dev.last_error_text();
  EXPECT_GE(dev.counters().reconnects, 1u);
  ASSERT_EQ(set.write(cmd), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return peer.with([](SlcanPtyDrive& d) { return d.drive().current_A(); }) > 1.9; }, 1.0));
  EXPECT_EQ(set.read(mono_s(), sf), BackendStatus::kOk);
  EXPECT_GE(dev.stats().emcy, 1u);  // the RPDO timeout (and its reset) were heard
  set.stop();
}

TEST(CanopenDevice, DriveFaultIsADeviceFault) {
  const std::string link = link_path("can-d");
  PeerDrive peer(link);
  CanopenDevice dev(device_config(link));
  ASSERT_EQ(dev.configure(), BackendStatus::kOk) << dev.last_error_text();
  ASSERT_EQ(dev.activate(), BackendStatus::kOk) << dev.last_error_text();
  peer.with([](SlcanPtyDrive& d) {
    std::string junk;
    Outbox out;
    d.drive().inject_fault(0x2310, out);
    // Hand the EMCY to the host through the adapter.
    CanFrame f;
    while (out.pop(f)) d.adapter().deliver(f, 0.0, junk);
    return 0;
  });
  SensorFrame sf;
  EXPECT_TRUE(eventually([&] { return dev.read(mono_s(), sf) != BackendStatus::kOk; }, 1.0));
  EXPECT_EQ(dev.state(), LifecycleState::kError);
  EXPECT_EQ(dev.last_error(), BackendStatus::kError);
  EXPECT_EQ(dev.stats().fault == MasterFault::kEmcy || dev.stats().fault == MasterFault::kDriveFault, true);
  dev.deactivate();
}

TEST(CanopenDevice, TorqueScalingAndSign) {
  CanopenConfig c = device_config("/nonexistent");
  c.rated_current_A = 4.0;
  c.max_current_A = 3.0;
  c.direction = -1;
  c.drive_counts_per_rev = 8000;
  CanopenDevice dev(c);
  EXPECT_EQ(dev.torque_permille(1.0), -250);
  EXPECT_EQ(dev.torque_permille(-2.0), 500);
  EXPECT_EQ(dev.torque_permille(10.0), -750);  // clamped to max_current_A
  EXPECT_EQ(dev.torque_permille(std::nan("")), 0);
  EXPECT_EQ(dev.encoder_counts(8000), -4000);
  EXPECT_EQ(dev.provides(), static_cast<std::uint32_t>(kProvidesMotor | kProvidesEncoder));
  EXPECT_EQ(dev.configure(), BackendStatus::kDisconnected);
  EXPECT_NE(dev.last_error_text().find("/nonexistent"), std::string::npos) << dev.last_error_text();
}

TEST(SocketCan, LoopbackOnVcan0) {
  if (!SocketCanTransport::kernel_supported())
    GTEST_SKIP() << "this kernel has no SocketCAN: socket(PF_CAN, SOCK_RAW, CAN_RAW) fails (EAFNOSUPPORT); "
                    "the test runs where a vcan0 interface exists";
  SocketCanTransport a("vcan0"), b("vcan0");
  if (a.open() != LinkStatus::kOk) GTEST_SKIP() << "no vcan0 interface here: " << a.error();
  ASSERT_EQ(b.open(), LinkStatus::kOk) << b.error();
  CanFrame f = sdo_upload(1, 0x1000, 0);
  ASSERT_EQ(a.send(f, 0.1), LinkStatus::kOk);
  CanFrame g;
  ASSERT_EQ(b.receive(g, 1.0), LinkStatus::kOk);
  EXPECT_EQ(g, f);
  CanFrame ext;
  ext.id = 0x1ABCDEF0;
  ext.extended = true;
  ext.dlc = 1;
  ext.data[0] = 0x5A;
  ASSERT_EQ(a.send(ext, 0.1), LinkStatus::kOk);
  ASSERT_EQ(b.receive(g, 1.0), LinkStatus::kOk);
  EXPECT_EQ(g, ext);
}

TEST(SocketCan, OpenFailureSaysWhy) {
  SocketCanTransport t("nosuchcan7");
  EXPECT_NE(t.open(), LinkStatus::kOk);
  if (!SocketCanTransport::kernel_supported()) {
    EXPECT_NE(t.error().find("no SocketCAN"), std::string::npos) << t.error();
  } else {
    EXPECT_NE(t.error().find("nosuchcan7"), std::string::npos) << t.error();
  }
}
