// gpt/xbee/xbee_device.hpp — the "xbee" device component: the wearable's
// foot switches over an XBee radio on a serial line (provides switches).
//
// `devices:` entry (docs/devices.md, docs/protocols.md):
//   - type: xbee
//     name: wearable          # optional, default "xbee"
//     path: /dev/ttyUSB0      # the radio's serial line (or a pty)
//     baud: 115200            # 0: leave the line speed alone (pseudo-terminals)
//     api_mode: 2             # the radio's AP setting: 1 or 2 (escaped)
//     resisted_side: left     # which shoe is the resisted one (payload bits 0-5 = left)
//     source: "0013A20040522BAA"   # optional: take frames only from this 64-bit address
//     io_lines: [0, 1, ...]   # I/O-sample wearables: DIO line of each of the 12
//                             # payload bits (left M1..M4 H1 H2, right ...), -1 = none
//     io_active_low: true     # I/O samples: a closed switch pulls its line low
// Link timeout: gait.link_timeout_s of the profile.
//
// Threads: the driver's I/O thread waits on the line (poll, 20 ms), feeds
// the parser and publishes the newest decoded switch mask with its
// CLOCK_MONOTONIC arrival time through a seqlock (gpt/serial/latest.hpp).
// The control thread's read() takes the newest sample: the switch mask,
// its arrival mapped to daemon time once per frame (so a stamp only moves
// when a frame arrives, as the core's link check expects), the frame
// counter; and kBackendRadioLost while the newest frame is older than the
// link timeout. The core judges staleness from the stamp (DESIGN §9.4).
// Unplug (EIO/hang-up): the I/O thread ends and the next read() returns
// kDisconnected, a device fault; DeviceSet recovery reopens the path with
// back-off.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "gpt/backend/device.hpp"
#include "gpt/serial/latest.hpp"
#include "gpt/serial/link_counters.hpp"
#include "gpt/serial/port.hpp"
#include "gpt/xbee/codec.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::xbee {

struct XbeeConfig {
  std::string name = "xbee";
  serial::PortConfig port;
  ApiMode mode = ApiMode::kEscaped;
  bool resisted_left = true;
  bool filter_source = false;
  std::uint64_t source = 0;
  std::array<int, 12> io_lines{0, 1, 2, 3, 4, 5, 6, 7, 8, 10, 11, 12};
  bool io_active_low = true;
  double link_timeout_s = 0.1;  ///< gait.link_timeout_s
};

/// Reads one `devices:` entry of type xbee (the `type` key already taken).
XbeeConfig read_xbee(yamlcheck::Reader& r, double link_timeout_s);

/// Payload-layout mask (left bits 0-5, right 6-11) → SensorFrame layout
/// (resisted bits 0-5, unresisted 6-11).
std::uint16_t to_frame_mask(std::uint16_t payload_mask, bool resisted_left) noexcept;
/// An I/O sample's DIO levels → payload-layout mask through the line table.
std::uint16_t io_to_payload_mask(std::uint16_t dio, std::uint16_t dio_mask, const std::array<int, 12>& lines,
                                 bool active_low) noexcept;

class XbeeDevice : public Device {
 public:
  explicit XbeeDevice(XbeeConfig c);
  ~XbeeDevice() override;
  const char* name() const noexcept override { return c_.name.c_str(); }
  std::uint32_t provides() const noexcept override { return kProvidesSwitches; }
  /// Text of the last open failure (service thread).
  const std::string& open_error() const noexcept { return open_error_; }
  std::string detail() const override { return open_error_; }
  /// Battery of the newest payload that carried one (percent, 0xFF unknown).
  std::uint8_t battery_pct() const noexcept { return battery_.load(std::memory_order_relaxed); }
  /// Parser counters in detail (any thread; approximate while running).
  std::uint32_t bad_checksum() const noexcept { return bad_checksum_.load(std::memory_order_relaxed); }
  std::uint32_t resyncs() const noexcept { return resyncs_.load(std::memory_order_relaxed); }

 protected:
  BackendStatus do_configure() override;
  BackendStatus do_activate() override;
  BackendStatus do_deactivate() override;
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand&) noexcept override { return BackendStatus::kOk; }
  DeviceCounters do_counters() const noexcept override;

 private:
  struct Sample {
    std::int64_t arrival_ns = 0;
    std::uint32_t count = 0;  ///< frames accepted so far (monotonic over reconnects)
    std::uint16_t mask = 0;   ///< SensorFrame layout
  };
  void run() noexcept;  // the I/O thread
  void accept(const std::uint8_t* data, std::size_t n) noexcept;

  XbeeConfig c_;
  serial::Port port_;
  std::string open_error_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> disconnected_{false};
  serial::Latest<Sample> latest_;
  Parser parser_;
  SeqTracker seq_;
  std::uint32_t accepted_ = 0;  // I/O thread
  std::atomic<std::uint8_t> battery_{kBatteryUnknown};
  // Counters (I/O thread writes, anyone reads); parser counters are added
  // to those of earlier connections.
  serial::LinkCounters link_;
  std::atomic<std::uint32_t> bad_checksum_{0}, resyncs_{0};
  ParserCounters base_{};
  std::uint32_t bad_payload_ = 0;
  // Control thread: the newest sample seen and its daemon-time stamp.
  std::uint32_t seen_count_ = 0;
  double stamp_s_ = -1.0;
};

}  // namespace gpt::xbee
