// gpt/daq/comedi_device.hpp — the Device component "comedi": a DAQ board
// driven through comedilib (Linux comedi drivers): analog outputs for the
// brake and motor current amplifiers, optionally an analog input for the
// load cell (§2.2.2; validation only, the controller never uses it).
//
// `devices:` entry:
//   - type: comedi
//     name: daq                  # 1..32 characters, default "daq"
//     device: /dev/comedi0
//     calibration: auto          # auto | none | a calibration file (comedi_soft_calibrate's)
//     period_s: 0.001            # the I/O thread's output/input period
//     brake:                     # each of brake, motor, load_cell optional; one at least
//       subdevice: -1            # -1: the board's first analog output (input for load_cell)
//       channel: 0
//       range: 0                 # comedi range index; must cover [min_V, max_V]
//       aref: ground             # ground | common | diff | other
//       amps_per_volt: 0.1       # amplifier gain (current mode)
//       offset_V: 0.0            # command voltage at zero current
//       min_V: 0.0               # the brake never needs a negative current (default offset_V)
//       max_V: 10.0
//     motor: {channel: 1, amps_per_volt: 0.4, min_V: -10, max_V: 10}
//     load_cell: {channel: 0, newtons_per_volt: 22.241, offset_V: 0}
//
// Conversion (gpt/daq/conversion.hpp): with `calibration: auto`, a
// software-calibrated board (SDF_SOFT_CALIBRATED, e.g. NI M-series on
// ni_pcimio) uses the polynomials of its calibration file
// (comedi_get_softcal_converter, comedi_from_physical / comedi_to_physical);
// a board whose driver exports a hardware calibration uses that
// (comedi_get_hardcal_converter); otherwise the range's linear map
// (comedi_from_phys / comedi_to_phys). notes() says which each channel got.
//
// Threads: configure() opens and checks the board (subdevice types,
// channel and range indices, the range's volts) and sets the outputs to
// their zero-current voltage; an own I/O thread writes the newest currents
// (atomics from the control thread) every period_s and reads the load cell,
// handing it over through a seqlock: the control thread never calls
// comedilib. A failed comedi_data_write/read (the board gone: ENODEV) stops
// the thread and makes read() fail (device fault; the DeviceSet recovers
// with back-off: close, open again). deactivate() writes zero current.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "gpt/backend/device.hpp"
#include "gpt/daq/conversion.hpp"
#include "gpt/serial/latest.hpp"
#include "gpt/yamlcheck/reader.hpp"

namespace gpt::daq {

struct ComediChannel {
  bool enabled = false;
  int subdevice = -1;
  int channel = 0;
  int range = 0;
  int aref = 0;  ///< AREF_GROUND 0, AREF_COMMON 1, AREF_DIFF 2, AREF_OTHER 3
};

struct ComediConfig {
  std::string name = "daq";
  std::string device = "/dev/comedi0";
  std::string calibration = "auto";  ///< auto | none | a file
  double period_s = 0.001;
  ComediChannel brake, motor, load_cell;
  AmpScale brake_scale, motor_scale;
  LoadScale load_scale;
};

/// Reads one `devices:` entry of type comedi (the `type` key already taken).
ComediConfig read_comedi(yamlcheck::Reader& r);

class ComediDevice : public Device {
 public:
  explicit ComediDevice(ComediConfig c);
  ~ComediDevice() override;

  const char* name() const noexcept override { return c_.name.c_str(); }
  std::uint32_t provides() const noexcept override;
  /// Service thread: why the last configure failed ("" if none).
  const std::string& last_error_text() const noexcept { return error_; }
  /// Which conversion each channel uses (after configure).
  const std::string& notes() const noexcept { return notes_; }

 protected:
  BackendStatus do_configure() override;
  BackendStatus do_activate() override;
  BackendStatus do_deactivate() override;
  BackendStatus do_read(double now_s, SensorFrame& out) noexcept override;
  BackendStatus do_write(const ActuatorCommand& cmd) noexcept override;
  DeviceCounters do_counters() const noexcept override;

 private:
  struct Sample {
    double load_cell_N;
    std::uint32_t samples;
    std::uint32_t errors;
    int failed_errno;  ///< 0 while the board answers
    bool failed;
  };
  struct Resolved {
    unsigned subdevice = 0;
    Converter conv;
  };
  BackendStatus resolve(const char* what, const ComediChannel& ch, int subd_type, double need_min_V,
                        double need_max_V, Resolved& out);
  void io_loop();
  void stop_thread() noexcept;
  void close_board() noexcept;
  bool write_outputs(double brake_A, double motor_A) noexcept;

  ComediConfig c_;
  void* dev_ = nullptr;  // comedi_t*
  Resolved brake_, motor_, load_;
  std::thread io_;
  std::atomic<bool> stop_{false};
  std::atomic<double> brake_A_{0.0};
  std::atomic<double> motor_A_{0.0};
  serial::Latest<Sample> latest_;
  std::uint32_t seen_samples_ = 0;  // [control thread]
  double load_N_ = 0.0;             // [control thread]
  double load_stamp_s_ = -1.0;      // [control thread]
  std::string error_;
  std::string notes_;
};

}  // namespace gpt::daq
