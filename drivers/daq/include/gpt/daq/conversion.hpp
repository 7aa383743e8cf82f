// gpt/daq/conversion.hpp — volts ↔ DAQ codes ↔ amperes / newtons, for the
// comedi device (gpt/daq/comedi_device.hpp). No device needed: the code ↔
// volt step calls libcomedi's own converters, which are pure functions.
//
//   amplifier (current mode):  I = amps_per_volt · (V − offset_V)
//                              V = offset_V + I / amps_per_volt
//   load cell (§2.2.2, 222.41 N capacity):  F = newtons_per_volt · (V − offset_V)
//   code ↔ volts:  a board with a calibration (software-calibrated boards'
//   calibration file, or the driver's hardware calibration) converts with
//   its polynomial (comedi_from_physical / comedi_to_physical); otherwise
//   the range's linear map (comedi_from_phys / comedi_to_phys). Codes are
//   clamped to [0, maxdata]; a NaN or infinite volt value gives the code of
//   the range's safe value (the caller's zero-current voltage).
#pragma once

#include <cstdint>

namespace gpt::daq {

/// A comedi conversion polynomial (comedi_polynomial_t): value =
/// Σ c[i] (x − origin)^i for i ≤ order.
struct Polynomial {
  double c[4]{};
  double origin = 0.0;
  unsigned order = 0;
};

class Converter {
 public:
  /// The range's linear map; maxdata ≥ 1, min_V < max_V.
  static Converter linear(double min_V, double max_V, std::uint32_t maxdata) noexcept;
  /// A calibration's polynomials (either may be absent for a one-way channel).
  static Converter calibrated(const Polynomial& from_volts, const Polynomial& to_volts, double min_V, double max_V,
                              std::uint32_t maxdata) noexcept;

  /// Volts → code, clamped to [0, maxdata]; non-finite → code of `safe_V`.
  std::uint32_t to_code(double volts, double safe_V = 0.0) const noexcept;
  /// Code → volts; the range's edges at the extreme codes (never NaN).
  double to_volts(std::uint32_t code) const noexcept;

  bool is_calibrated() const noexcept { return calibrated_; }
  double min_V() const noexcept { return min_V_; }
  double max_V() const noexcept { return max_V_; }
  std::uint32_t maxdata() const noexcept { return maxdata_; }

 private:
  double min_V_ = -10.0, max_V_ = 10.0;
  std::uint32_t maxdata_ = 65535;
  bool calibrated_ = false;
  Polynomial from_{}, to_{};
};

/// An amplifier's command input (brake or motor), in current mode.
struct AmpScale {
  double amps_per_volt = 0.1;  ///< transconductance
  double offset_V = 0.0;       ///< command voltage at zero current
  double min_V = -10.0;        ///< the voltage window allowed on this output
  double max_V = 10.0;
  /// Volts to command `current_A`, clamped to [min_V, max_V]; NaN → the zero-current voltage.
  double volts_for(double current_A) const noexcept;
  double current_for(double volts) const noexcept;
};

/// A load cell amplifier's output.
struct LoadScale {
  double newtons_per_volt = 22.241;  ///< 222.41 N full scale over 10 V (§2.2.2)
  double offset_V = 0.0;
  double newtons_for(double volts) const noexcept { return newtons_per_volt * (volts - offset_V); }
};

}  // namespace gpt::daq
