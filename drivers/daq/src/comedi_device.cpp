// The "comedi" device component; see gpt/daq/comedi_device.hpp.
#include "gpt/daq/comedi_device.hpp"

#include <comedilib.h>
#include <errno.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gpt/rt/rt.hpp"

namespace gpt::daq {

static_assert(std::atomic<double>::is_always_lock_free, "the control thread hands currents over through atomics");

namespace {
comedi_t* as_dev(void* p) noexcept { return static_cast<comedi_t*>(p); }

const std::vector<std::string> kArefs{"ground", "common", "diff", "other"};

void read_channel(yamlcheck::Reader& r, const char* key, ComediChannel& ch, bool output, AmpScale* amp,
                  LoadScale* load) {
  if (!r.has(key)) return;
  yamlcheck::Reader s = r.child(key);
  ch.enabled = true;
  s.opt("subdevice", ch.subdevice, yamlcheck::between(-1, 255));
  s.opt("channel", ch.channel, yamlcheck::between(0, 255));
  s.opt("range", ch.range, yamlcheck::between(0, 255));
  s.opt_enum("aref", ch.aref, kArefs);
  if (output) {
    if (!s.has("amps_per_volt")) s.error("amps_per_volt: the amplifier's gain (A/V) is required");
    s.opt("amps_per_volt", amp->amps_per_volt, yamlcheck::Range{0.0, 100.0, true, false});
    s.opt("offset_V", amp->offset_V, yamlcheck::between(-10.0, 10.0));
    amp->min_V = std::string(key) == "brake" ? amp->offset_V : -10.0;
    amp->max_V = 10.0;
    s.opt("min_V", amp->min_V, yamlcheck::between(-10.0, 10.0));
    s.opt("max_V", amp->max_V, yamlcheck::between(-10.0, 10.0));
    if (amp->min_V >= amp->max_V) s.error("must be below max_V", "min_V");
    if (amp->offset_V < amp->min_V || amp->offset_V > amp->max_V)
      s.error("the zero-current voltage must lie in [min_V, max_V]", "offset_V");
  } else {
    if (!s.has("newtons_per_volt")) s.error("newtons_per_volt: the load cell amplifier's scale (N/V) is required");
    s.opt("newtons_per_volt", load->newtons_per_volt, yamlcheck::Range{-1e6, 1e6, false, false});
    if (load->newtons_per_volt == 0.0) s.error("must not be 0", "newtons_per_volt");
    s.opt("offset_V", load->offset_V, yamlcheck::between(-10.0, 10.0));
  }
  s.finish();
}

Polynomial from_comedi(const comedi_polynomial_t& p) noexcept {
  Polynomial q;
  for (int i = 0; i < 4; ++i) q.c[i] = p.coefficients[i];
  q.origin = p.expansion_origin;
  q.order = p.order;
  return q;
}
}  // namespace

ComediConfig read_comedi(yamlcheck::Reader& r) {
  ComediConfig c;
  r.opt("name", c.name);
  if (c.name.empty() || c.name.size() > 32) r.error("must be 1..32 characters", "name");
  r.opt("device", c.device);
  if (c.device.empty()) r.error("must not be empty", "device");
  r.opt("calibration", c.calibration);
  if (c.calibration.empty()) r.error("auto, none or a calibration file", "calibration");
  r.opt("period_s", c.period_s, yamlcheck::between(0.0002, 0.1));
  read_channel(r, "brake", c.brake, true, &c.brake_scale, nullptr);
  read_channel(r, "motor", c.motor, true, &c.motor_scale, nullptr);
  read_channel(r, "load_cell", c.load_cell, false, nullptr, &c.load_scale);
  if (!c.brake.enabled && !c.motor.enabled && !c.load_cell.enabled)
    r.error("a comedi device needs at least one of brake, motor, load_cell");
  return c;
}

ComediDevice::ComediDevice(ComediConfig c) : c_(std::move(c)) {}

ComediDevice::~ComediDevice() {
  stop_thread();
  close_board();
}

std::uint32_t ComediDevice::provides() const noexcept {
  return (c_.brake.enabled ? kProvidesBrake : 0u) | (c_.motor.enabled ? kProvidesMotor : 0u) |
         (c_.load_cell.enabled ? kProvidesLoadCell : 0u);
}

void ComediDevice::close_board() noexcept {
  if (dev_ != nullptr) comedi_close(as_dev(dev_));
  dev_ = nullptr;
}

BackendStatus ComediDevice::resolve(const char* what, const ComediChannel& ch, int subd_type, double need_min_V,
                                    double need_max_V, Resolved& out) {
  comedi_t* d = as_dev(dev_);
  const std::string where = c_.device + " " + what;
  int subd = ch.subdevice;
  if (subd < 0) {
    subd = comedi_find_subdevice_by_type(d, subd_type, 0);
    if (subd < 0) {
      error_ = where + ": the board has no analog " + (subd_type == COMEDI_SUBD_AO ? "output" : "input") + " subdevice";
      return BackendStatus::kError;
    }
  } else if (comedi_get_subdevice_type(d, static_cast<unsigned>(subd)) != subd_type) {
    error_ = where + ": subdevice " + std::to_string(subd) + " is not an analog " +
             (subd_type == COMEDI_SUBD_AO ? "output" : "input");
    return BackendStatus::kError;
  }
  const auto s = static_cast<unsigned>(subd);
  const int nch = comedi_get_n_channels(d, s);
  if (ch.channel >= nch) {
    error_ = where + ": channel " + std::to_string(ch.channel) + " does not exist (subdevice " + std::to_string(subd) +
             " has " + std::to_string(nch) + ")";
    return BackendStatus::kError;
  }
  const auto chan = static_cast<unsigned>(ch.channel);
  const int nr = comedi_get_n_ranges(d, s, chan);
  if (ch.range >= nr) {
    error_ = where + ": range " + std::to_string(ch.range) + " does not exist (" + std::to_string(nr) + " ranges)";
    return BackendStatus::kError;
  }
  const auto rng_i = static_cast<unsigned>(ch.range);
  comedi_range* rng = comedi_get_range(d, s, chan, rng_i);
  const lsampl_t maxdata = comedi_get_maxdata(d, s, chan);
  if (rng == nullptr || maxdata == 0) {
    error_ = where + ": cannot read range " + std::to_string(ch.range) + ": " + comedi_strerror(comedi_errno());
    return BackendStatus::kError;
  }
  if (rng->unit != UNIT_volt || rng->min > need_min_V + 1e-9 || rng->max < need_max_V - 1e-9) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": range %d is [%g, %g] %s; [%g, %g] V is needed", ch.range, rng->min, rng->max,
                  rng->unit == UNIT_volt ? "V" : "(not volts)", need_min_V, need_max_V);
    error_ = where + buf;
    return BackendStatus::kError;
  }
  out.subdevice = s;
  out.conv = Converter::linear(rng->min, rng->max, maxdata);
  std::string how = "linear range map";
  if (c_.calibration != "none") {
    comedi_polynomial_t from{}, to{};
    const int flags = comedi_get_subdevice_flags(d, s);
    if (flags >= 0 && (flags & SDF_SOFT_CALIBRATED) != 0) {
      char* path = c_.calibration == "auto" ? comedi_get_default_calibration_path(d) : strdup(c_.calibration.c_str());
      comedi_calibration_t* cal = path != nullptr ? comedi_parse_calibration_file(path) : nullptr;
      if (cal != nullptr && comedi_get_softcal_converter(s, chan, rng_i, COMEDI_FROM_PHYSICAL, cal, &from) == 0 &&
          comedi_get_softcal_converter(s, chan, rng_i, COMEDI_TO_PHYSICAL, cal, &to) == 0) {
        out.conv = Converter::calibrated(from_comedi(from), from_comedi(to), rng->min, rng->max, maxdata);
        how = std::string("software calibration from ") + path;
      } else {
        how = std::string("linear range map (soft-calibrated board, no usable calibration in ") +
              (path != nullptr ? path : "?") + "; run comedi_soft_calibrate)";
      }
      if (cal != nullptr) comedi_cleanup_calibration(cal);
      std::free(path);
    } else if (comedi_get_hardcal_converter(d, s, chan, rng_i, COMEDI_FROM_PHYSICAL, &from) == 0 &&
               comedi_get_hardcal_converter(d, s, chan, rng_i, COMEDI_TO_PHYSICAL, &to) == 0) {
      out.conv = Converter::calibrated(from_comedi(from), from_comedi(to), rng->min, rng->max, maxdata);
      how = "hardware calibration";
    }
  }
  notes_ += std::string(what) + ": subdevice " + std::to_string(s) + " channel " + std::to_string(chan) + ", " + how +
            "\n";
  return BackendStatus::kOk;
}

bool ComediDevice::write_outputs(double brake_A, double motor_A) noexcept {
  comedi_t* d = as_dev(dev_);
  if (c_.brake.enabled) {
    const double v = c_.brake_scale.volts_for(brake_A);
    if (comedi_data_write(d, brake_.subdevice, static_cast<unsigned>(c_.brake.channel),
                          static_cast<unsigned>(c_.brake.range), static_cast<unsigned>(c_.brake.aref),
                          brake_.conv.to_code(v, c_.brake_scale.offset_V)) < 0)
      return false;
  }
  if (c_.motor.enabled) {
    const double v = c_.motor_scale.volts_for(motor_A);
    if (comedi_data_write(d, motor_.subdevice, static_cast<unsigned>(c_.motor.channel),
                          static_cast<unsigned>(c_.motor.range), static_cast<unsigned>(c_.motor.aref),
                          motor_.conv.to_code(v, c_.motor_scale.offset_V)) < 0)
      return false;
  }
  return true;
}

BackendStatus ComediDevice::do_configure() {
  stop_thread();
  close_board();
  notes_.clear();
  latest_.reset();
  comedi_t* d = comedi_open(c_.device.c_str());
  if (d == nullptr) {
    const int e = errno;
    error_ = "comedi_open " + c_.device + ": " + comedi_strerror(comedi_errno());
    if (e == ENOENT) error_ += " (no comedi device: is the board's comedi driver loaded?)";
    return BackendStatus::kDisconnected;
  }
  dev_ = d;
  BackendStatus s = BackendStatus::kOk;
  if (c_.brake.enabled)
    s = resolve("brake", c_.brake, COMEDI_SUBD_AO, c_.brake_scale.min_V, c_.brake_scale.max_V, brake_);
  if (s == BackendStatus::kOk && c_.motor.enabled)
    s = resolve("motor", c_.motor, COMEDI_SUBD_AO, c_.motor_scale.min_V, c_.motor_scale.max_V, motor_);
  if (s == BackendStatus::kOk && c_.load_cell.enabled) s = resolve("load_cell", c_.load_cell, COMEDI_SUBD_AI, 0.0, 0.0, load_);
  if (s == BackendStatus::kOk && !write_outputs(0.0, 0.0)) {
    error_ = c_.device + ": writing zero current: " + comedi_strerror(comedi_errno());
    s = BackendStatus::kError;
  }
  if (s != BackendStatus::kOk) {
    close_board();
    return s;
  }
  error_.clear();
  return BackendStatus::kOk;
}

void ComediDevice::io_loop() {
  comedi_t* d = as_dev(dev_);
  Sample smp{};
  const auto period_ns = static_cast<std::int64_t>(c_.period_s * 1e9);
  std::int64_t next = rt::monotonic_ns();
  while (!stop_.load(std::memory_order_acquire)) {
    if (!write_outputs(brake_A_.load(std::memory_order_acquire), motor_A_.load(std::memory_order_acquire))) {
      smp.failed = true;
      smp.failed_errno = comedi_errno();
      ++smp.errors;
      latest_.write(smp);
      break;
    }
    if (c_.load_cell.enabled) {
      lsampl_t code = 0;
      if (comedi_data_read(d, load_.subdevice, static_cast<unsigned>(c_.load_cell.channel),
                           static_cast<unsigned>(c_.load_cell.range), static_cast<unsigned>(c_.load_cell.aref),
                           &code) < 0) {
        smp.failed = true;
        smp.failed_errno = comedi_errno();
        ++smp.errors;
        latest_.write(smp);
        break;
      }
      smp.load_cell_N = c_.load_scale.newtons_for(load_.conv.to_volts(code));
      ++smp.samples;
    }
    latest_.write(smp);
    next += period_ns;
    const std::int64_t now = rt::monotonic_ns();
    if (next < now) next = now;  // overrun: no burst of catch-up writes
    rt::sleep_until_ns(next);
  }
}

void ComediDevice::stop_thread() noexcept {
  stop_.store(true, std::memory_order_release);
  if (io_.joinable()) io_.join();
}

BackendStatus ComediDevice::do_activate() {
  if (dev_ == nullptr) return BackendStatus::kNotActive;
  brake_A_.store(0.0);
  motor_A_.store(0.0);
  seen_samples_ = 0;
  stop_.store(false);
  io_ = std::thread([this] {
    (void)rt::enter_io_thread();  // below the control thread (gpt/rt/rt.hpp)
    io_loop();
  });
  return BackendStatus::kOk;
}

BackendStatus ComediDevice::do_deactivate() {
  brake_A_.store(0.0);
  motor_A_.store(0.0);
  stop_thread();
  if (dev_ != nullptr) (void)write_outputs(0.0, 0.0);  // zero current, whatever the thread managed
  close_board();
  return BackendStatus::kOk;
}

// [control thread]
BackendStatus ComediDevice::do_read(double now_s, SensorFrame& out) noexcept {
  Sample s{};
  if (latest_.read(s)) {
    if (s.failed) return s.failed_errno == ENODEV || s.failed_errno == EIO ? BackendStatus::kDisconnected : BackendStatus::kError;
    if (s.samples != seen_samples_) {
      seen_samples_ = s.samples;
      load_N_ = s.load_cell_N;
      load_stamp_s_ = now_s;
    }
  }
  if (c_.load_cell.enabled) {
    out.load_cell_N = load_N_;
    out.load_cell_stamp_s = load_stamp_s_;
  }
  return BackendStatus::kOk;
}

// [control thread]
BackendStatus ComediDevice::do_write(const ActuatorCommand& cmd) noexcept {
  brake_A_.store(cmd.brake_current_A, std::memory_order_release);
  motor_A_.store(cmd.motor_current_A, std::memory_order_release);
  return BackendStatus::kOk;
}

DeviceCounters ComediDevice::do_counters() const noexcept {
  Sample s{};
  (void)latest_.read(s, 64);
  DeviceCounters c;
  c.frames = s.samples;
  c.bad_frames = s.errors;
  return c;
}

}  // namespace gpt::daq
