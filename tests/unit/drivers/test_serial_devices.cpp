// The "xbee" and "mcu" device components against a pseudo-terminal peer
// playing the wearable's radio and the microcontroller: samples reach the
// SensorFrame with stamps that move only with new frames, counters count,
// set-points reach the peer, the handshake is refused for another protocol
// version, and an unplug (the master closed) is a device fault that the
// DeviceSet recovers from once the line is back. Each test runs about
// 0.5 to 2 s of real time.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gpt/drivers/mock_device.hpp"
#include "gpt/mcu/mcu_device.hpp"
#include "gpt/mcu/protocol.hpp"
#include "gpt/rt/rt.hpp"
#include "gpt/serial/pty.hpp"
#include "gpt/xbee/codec.hpp"
#include "gpt/xbee/xbee_device.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace gpt;

namespace {

std::string temp_link(const char* tag) {
  const fs::path dir = gpt::test::process_dir("gpt-devices-test");
  return (dir / tag).string();
}

double mono_s() { return 1e-9 * static_cast<double>(rt::monotonic_ns()); }

void send_xbee(serial::PtyMaster& m, std::uint16_t seq, std::uint16_t mask, xbee::ApiMode mode = xbee::ApiMode::kEscaped) {
  std::uint8_t d[32] = {xbee::kRx16, 0x12, 0x34, 40, 0};
  const std::size_t n = 5 + xbee::encode_payload({seq, mask, 88}, d + 5);
  std::uint8_t w[80];
  const std::size_t k = xbee::encode_frame(d, n, mode, w, sizeof w);
  (void)m.write(w, k);
}

// Poll a condition for up to timeout_s.
template <typename F>
bool eventually(F f, double timeout_s = 2.0) {
  const double end = mono_s() + timeout_s;
  while (mono_s() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return f();
}

// The microcontroller on a pty: answers the handshake, reports at 200 Hz,
// keeps the outputs it was sent (zeroed by its command timeout).
class McuPeer {
 public:
  explicit McuPeer(std::string link, std::uint8_t major = mcu::kVersionMajor) : link_(std::move(link)), major_(major) {
    EXPECT_TRUE(m_.open(link_)) << m_.error();
    thread_ = std::thread([this] { run(); });
  }
  ~McuPeer() {
    stop_ = true;
    thread_.join();
    m_.remove();
  }
  void unplug() { unplug_req_ = 1; while (unplug_req_ != 0) std::this_thread::sleep_for(1ms); }
  void replug() { unplug_req_ = 2; while (unplug_req_ != 0) std::this_thread::sleep_for(1ms); }
  std::atomic<double> brake_A{-1}, motor_A{-1};
  std::atomic<std::uint32_t> encoder{0xFFFFFF00u};
  std::atomic<std::uint32_t> setpoints{0};

 private:
  void run() {
    mcu::DeviceSide dev(mcu::kCapEncoder | mcu::kCapLoadCell | mcu::kCapBrake | mcu::kCapMotor, 200);
    std::uint8_t buf[256], out[8 * mcu::kMaxWire];
    double next = mono_s();
    std::uint16_t seq = 0;
    while (!stop_) {
      if (unplug_req_ == 1) {
        m_.close();
        dev.reset();
        unplug_req_ = 0;
      } else if (unplug_req_ == 2) {
        EXPECT_TRUE(m_.open(link_));
        unplug_req_ = 0;
      }
      if (!m_.is_open()) {
        std::this_thread::sleep_for(1ms);
        continue;
      }
      (void)m_.wait_readable(0.001);
      const serial::IoResult r = m_.read(buf, sizeof buf);
      const double now = mono_s();
      if (major_ != mcu::kVersionMajor) {
        // A microcontroller of another protocol generation.
        mcu::Stream s;
        bool hello = false;
        s.feed(buf, r.bytes, [&](const mcu::Message& msg) { hello |= msg.type == mcu::kHello; });
        if (hello) {
          mcu::HelloReply hr;
          hr.major = major_;
          const std::size_t n = mcu::encode(hr, out);
          (void)m_.write(out, n);
        }
        continue;
      }
      const std::size_t k = dev.feed(buf, r.bytes, now, out, sizeof out);
      if (k > 0) (void)m_.write(out, k);
      setpoints = dev.setpoints();
      double b, mo;
      dev.outputs(now, b, mo);
      brake_A = b;
      motor_A = mo;
      if (dev.greeted() && now >= next) {
        mcu::Sensor se;
        se.seq = seq++;
        se.encoder = encoder.load();
        encoder += 7;
        se.load_cN = 4250;
        se.status = mcu::kStatusLoadNew | (dev.timed_out(now) ? mcu::kStatusTimedOut : 0);
        const std::size_t n = mcu::encode(se, out);
        (void)m_.write(out, n);
        next = now + 0.005;
      }
    }
  }
  serial::PtyMaster m_;
  std::string link_;
  std::uint8_t major_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> unplug_req_{0};
};

std::unique_ptr<Device> mock_brake() {
  drivers::MockConfig c;
  c.name = "amps";
  c.provides = kProvidesBrake | kProvidesMotor;
  return std::make_unique<drivers::MockDevice>(c);
}

}  // namespace

TEST(XbeeDevice, FramesReachTheFrameWithStampsAndCounters) {
  serial::PtyMaster m;
  const std::string link = temp_link("xbee1");
  ASSERT_TRUE(m.open(link));
  xbee::XbeeConfig c;
  c.port = {link, 0};
  c.resisted_left = false;  // the right shoe is resisted: halves swap
  c.link_timeout_s = 0.1;
  xbee::XbeeDevice dev(c);
  ASSERT_EQ(dev.configure(), BackendStatus::kOk) << dev.open_error();
  ASSERT_EQ(dev.activate(), BackendStatus::kOk);

  SensorFrame f;
  const double t0 = mono_s();
  auto now = [&] { return mono_s() - t0; };
  ASSERT_EQ(dev.read(now(), f), BackendStatus::kOk);
  EXPECT_LT(f.switches_stamp_s, 0.0);  // nothing yet
  EXPECT_NE(f.backend_flags & kBackendRadioLost, 0u);

  send_xbee(m, 10, 0x003);  // left M1 M2 → unresisted bits 6, 7
  ASSERT_TRUE(eventually([&] { return dev.read(now(), f) == BackendStatus::kOk && f.radio_frames == 1; }));
  EXPECT_EQ(f.switches, 0x0C0);
  const double stamp = f.switches_stamp_s;
  EXPECT_GE(stamp, 0.0);
  EXPECT_LE(stamp, now());
  EXPECT_EQ(f.backend_flags & kBackendRadioLost, 0u);
  std::this_thread::sleep_for(5ms);
  ASSERT_EQ(dev.read(now(), f), BackendStatus::kOk);
  EXPECT_EQ(f.switches_stamp_s, stamp);  // no new frame: the stamp stands still

  // A corrupted frame, a gap of two, then a good frame.
  const std::uint8_t junk[] = {0x7E, 0x00, 0x03, 0x81, 0x00, 0x00, 0x00};
  (void)m.write(junk, sizeof junk);
  send_xbee(m, 13, 0x040);  // right M1 → resisted bit 0
  ASSERT_TRUE(eventually([&] { return dev.read(now(), f) == BackendStatus::kOk && f.radio_frames == 2; }));
  EXPECT_EQ(f.switches, 0x001);
  EXPECT_GT(f.switches_stamp_s, stamp);
  const DeviceCounters k = dev.counters();
  EXPECT_EQ(k.frames, 2u);
  EXPECT_EQ(k.gaps, 2u);
  EXPECT_GE(k.bad_frames, 1u);
  EXPECT_EQ(dev.battery_pct(), 88);

  // Silence beyond the link timeout: radio lost, still no fault.
  std::this_thread::sleep_for(150ms);
  ASSERT_EQ(dev.read(now(), f), BackendStatus::kOk);
  EXPECT_NE(f.backend_flags & kBackendRadioLost, 0u);
  EXPECT_EQ(dev.deactivate(), BackendStatus::kOk);
  m.remove();
}

TEST(XbeeDevice, MissingPathIsADisconnectionNamingIt) {
  xbee::XbeeConfig c;
  c.port = {"/nonexistent/gpt-xbee", 0};
  xbee::XbeeDevice dev(c);
  EXPECT_EQ(dev.configure(), BackendStatus::kDisconnected);
  EXPECT_NE(dev.open_error().find("/nonexistent/gpt-xbee"), std::string::npos);
}

TEST(XbeeDevice, UnplugIsAFaultAndTheSetRecoversAfterReplug) {
  serial::PtyMaster m;
  const std::string link = temp_link("xbee2");
  ASSERT_TRUE(m.open(link));
  xbee::XbeeConfig c;
  c.port = {link, 0};
  std::vector<std::unique_ptr<Device>> v;
  v.push_back(std::make_unique<xbee::XbeeDevice>(c));
  v.push_back(mock_brake());
  DeviceSet set(std::move(v));
  set.min_backoff_s = 0.02;
  set.max_backoff_s = 0.1;
  ASSERT_EQ(set.start(), BackendStatus::kOk);
  set.set_consent(true);
  const double t0 = mono_s();
  auto now = [&] { return mono_s() - t0; };
  SensorFrame f;
  send_xbee(m, 1, 0x001);
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) == BackendStatus::kOk && f.radio_frames == 1; }));

  m.close();  // unplugged
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) != BackendStatus::kOk; }));
  EXPECT_NE(f.backend_flags & kBackendDeviceFault, 0u);
  EXPECT_EQ(set.device(0).state(), LifecycleState::kError);
  EXPECT_EQ(set.device(0).last_error(), BackendStatus::kDisconnected);
  // While it is gone, recovery fails and backs off; the set keeps reading.
  EXPECT_EQ(set.service(now()), 1u);

  ASSERT_TRUE(m.open(link));  // plugged back in
  ASSERT_TRUE(eventually([&] { return set.service(now()) == 0; }, 3.0));
  send_xbee(m, 2, 0x002);
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) == BackendStatus::kOk && f.radio_frames == 2; }));
  EXPECT_EQ(f.switches, 0x002);
  EXPECT_EQ(f.backend_flags & kBackendDeviceFault, 0u);
  EXPECT_EQ(set.counters().reconnects, 1u);
  set.stop();
  m.remove();
}

TEST(XbeeDevice, IoSampleFramesThroughTheLineTable) {
  serial::PtyMaster m;
  const std::string link = temp_link("xbee3");
  ASSERT_TRUE(m.open(link));
  xbee::XbeeConfig c;
  c.port = {link, 0};
  c.mode = xbee::ApiMode::kUnescaped;
  c.io_lines = {4, 2, -1, -1, 3, -1, -1, -1, -1, -1, -1, -1};
  c.io_active_low = false;
  xbee::XbeeDevice dev(c);
  ASSERT_EQ(dev.configure(), BackendStatus::kOk);
  ASSERT_EQ(dev.activate(), BackendStatus::kOk);
  // Digi's 0x92 example: DIO2, DIO3, DIO4 sampled; DIO2 and DIO4 high.
  const std::uint8_t digi92[] = {0x7E, 0x00, 0x14, 0x92, 0x00, 0x13, 0xA2, 0x00, 0x40, 0x52, 0x2B, 0xAA,
                                 0x7D, 0x84, 0x01, 0x01, 0x00, 0x1C, 0x02, 0x00, 0x14, 0x02, 0x25, 0xF5};
  (void)m.write(digi92, sizeof digi92);
  SensorFrame f;
  ASSERT_TRUE(eventually([&] { return dev.read(0.0, f) == BackendStatus::kOk && f.radio_frames == 1; }));
  EXPECT_EQ(f.switches, 0x003);  // bit 0 ← DIO4 high, bit 1 ← DIO2 high, bit 4 ← DIO3 low
  (void)dev.deactivate();
  m.remove();
}

TEST(McuDevice, HandshakeSensorsAndSetpoints) {
  const std::string link = temp_link("mcu1");
  McuPeer peer(link);
  mcu::McuConfig c;
  c.port = {link, 0};
  c.provides = kProvidesEncoder | kProvidesLoadCell | kProvidesBrake | kProvidesMotor;
  mcu::McuDevice dev(c);
  ASSERT_EQ(dev.configure(), BackendStatus::kOk) << dev.open_error();
  EXPECT_EQ(dev.hello().command_timeout_ms, mcu::kCommandTimeoutMs);
  ASSERT_EQ(dev.activate(), BackendStatus::kOk);
  const double t0 = mono_s();
  auto now = [&] { return mono_s() - t0; };
  SensorFrame f;
  ASSERT_TRUE(eventually([&] { return dev.read(now(), f) == BackendStatus::kOk && f.encoder_stamp_s >= 0; }));
  // The peer's counter starts just below 2^32 and wraps: counts keep rising by 7 per report.
  ASSERT_TRUE(eventually([&] { (void)dev.read(now(), f); return f.encoder_counts > 7 * 40; }));
  EXPECT_LT(f.encoder_counts, 7 * 1000);
  EXPECT_NEAR(f.load_cell_N, 42.5, 1e-9);
  EXPECT_GE(f.load_cell_stamp_s, 0.0);
  EXPECT_EQ(f.backend_flags & kBackendSerialLost, 0u);

  ASSERT_EQ(dev.write({1.25, -0.5}), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return std::fabs(peer.brake_A - 1.25) < 1e-9 && std::fabs(peer.motor_A + 0.5) < 1e-9; }));
  // NaN never reaches the wire: it is sent as zero.
  ASSERT_EQ(dev.write({std::nan(""), 0.3}), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return peer.brake_A == 0.0 && std::fabs(peer.motor_A - 0.3) < 1e-9; }));
  const DeviceCounters k = dev.counters();
  EXPECT_GT(k.frames, 40u);
  EXPECT_EQ(k.gaps, 0u);

  // Deactivate: the last set-point switches the outputs off.
  (void)dev.deactivate();
  EXPECT_TRUE(eventually([&] { return peer.brake_A == 0.0 && peer.motor_A == 0.0; }));
}

TEST(McuDevice, CommandTimeoutZeroesTheOutputsWhenTheHostGoesQuiet) {
  // A host that greets, sends one set-point and then falls silent (as if
  // gptd hung): the microcontroller's side zeroes both outputs once no
  // set-point came for its command timeout (100 ms).
  const std::string link = temp_link("mcu2");
  McuPeer peer(link);
  serial::Port host;
  ASSERT_EQ(host.open({link, 0}), serial::IoStatus::kOk) << host.error();
  std::uint8_t w[mcu::kMaxWire];
  std::size_t n = mcu::encode(mcu::Hello{}, w);
  ASSERT_EQ(host.write_all(w, n, 0.1).status, serial::IoStatus::kOk);
  std::this_thread::sleep_for(20ms);
  n = mcu::encode(mcu::Setpoint{1, 2000, 1000, 1}, w);
  ASSERT_EQ(host.write_all(w, n, 0.1).status, serial::IoStatus::kOk);
  const double sent = mono_s();
  ASSERT_TRUE(eventually([&] { return std::fabs(peer.brake_A - 2.0) < 1e-9; }, 0.09));
  EXPECT_NEAR(peer.motor_A, 1.0, 1e-9);
  ASSERT_TRUE(eventually([&] { return peer.brake_A == 0.0 && peer.motor_A == 0.0; }, 1.0));
  const double off_after = mono_s() - sent;
  EXPECT_GE(off_after, 0.1 - 0.005);  // not before the stated timeout
  EXPECT_LT(off_after, 0.5);          // and soon after it (generous for a loaded machine)
}

TEST(McuDevice, RefusesAnotherProtocolVersionAndSilence) {
  const std::string link = temp_link("mcu3");
  {
    McuPeer peer(link, mcu::kVersionMajor + 1);
    mcu::McuConfig c;
    c.port = {link, 0};
    c.handshake_timeout_s = 0.5;
    mcu::McuDevice dev(c);
    EXPECT_EQ(dev.configure(), BackendStatus::kError);
    EXPECT_NE(dev.open_error().find("protocol 2.0"), std::string::npos) << dev.open_error();
  }
  serial::PtyMaster silent;
  ASSERT_TRUE(silent.open(link));
  mcu::McuConfig c;
  c.port = {link, 0};
  c.handshake_timeout_s = 0.3;
  mcu::McuDevice dev(c);
  EXPECT_EQ(dev.configure(), BackendStatus::kTimeout);
  EXPECT_NE(dev.open_error().find("no answer"), std::string::npos) << dev.open_error();
  silent.remove();
}

TEST(McuDevice, UnplugIsAFaultAndTheSetRecoversAfterReplug) {
  const std::string link = temp_link("mcu4");
  McuPeer peer(link);
  mcu::McuConfig c;
  c.port = {link, 0};
  c.provides = kProvidesEncoder | kProvidesBrake | kProvidesMotor;
  std::vector<std::unique_ptr<Device>> v;
  v.push_back(std::make_unique<mcu::McuDevice>(c));
  DeviceSet set(std::move(v));
  set.min_backoff_s = 0.02;
  set.max_backoff_s = 0.1;
  ASSERT_EQ(set.start(), BackendStatus::kOk);
  set.set_consent(true);
  const double t0 = mono_s();
  auto now = [&] { return mono_s() - t0; };
  SensorFrame f;
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) == BackendStatus::kOk && f.encoder_stamp_s >= 0; }));
  ASSERT_EQ(set.write({1.0, 0.0}), BackendStatus::kOk);
  ASSERT_TRUE(eventually([&] { return std::fabs(peer.brake_A - 1.0) < 1e-9; }));

  peer.unplug();
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) != BackendStatus::kOk; }));
  EXPECT_EQ(set.device(0).state(), LifecycleState::kError);
  EXPECT_EQ(set.service(now()), 1u);  // still gone
  peer.replug();
  ASSERT_TRUE(eventually([&] { return set.service(now()) == 0; }, 3.0));
  const double stamp_before = f.encoder_stamp_s;
  ASSERT_TRUE(eventually([&] { return set.read(now(), f) == BackendStatus::kOk && f.encoder_stamp_s > stamp_before; }));
  // After the replug the outputs are zero until the host sends again; it
  // sends the newest command, which the loop gives anew.
  ASSERT_EQ(set.write({0.5, 0.0}), BackendStatus::kOk);
  EXPECT_TRUE(eventually([&] { return std::fabs(peer.brake_A - 0.5) < 1e-9; }));
  EXPECT_EQ(set.counters().reconnects, 1u);
  set.stop();
}
