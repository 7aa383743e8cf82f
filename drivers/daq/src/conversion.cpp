// Conversions; see gpt/daq/conversion.hpp.
#include "gpt/daq/conversion.hpp"

#include <comedilib.h>

#include <algorithm>
#include <cmath>

namespace gpt::daq {

namespace {
comedi_polynomial_t to_comedi(const Polynomial& p) noexcept {
  comedi_polynomial_t c{};
  for (int i = 0; i < 4; ++i) c.coefficients[i] = p.c[i];
  c.expansion_origin = p.origin;
  c.order = std::min(p.order, 3u);
  return c;
}
}  // namespace

Converter Converter::linear(double min_V, double max_V, std::uint32_t maxdata) noexcept {
  Converter c;
  c.min_V_ = min_V;
  c.max_V_ = max_V;
  c.maxdata_ = maxdata;
  return c;
}

Converter Converter::calibrated(const Polynomial& from_volts, const Polynomial& to_volts, double min_V, double max_V,
                                std::uint32_t maxdata) noexcept {
  Converter c = linear(min_V, max_V, maxdata);
  c.calibrated_ = true;
  c.from_ = from_volts;
  c.to_ = to_volts;
  return c;
}

std::uint32_t Converter::to_code(double volts, double safe_V) const noexcept {
  if (!std::isfinite(volts)) volts = safe_V;
  if (!std::isfinite(volts)) volts = 0.0;
  volts = std::clamp(volts, min_V_, max_V_);
  if (calibrated_) {
    // comedi_from_physical evaluates the polynomial and rounds; its result
    // is not bounded by maxdata, so clamp here. Evaluate in double first to
    // catch negative values before they wrap in lsampl_t.
    const comedi_polynomial_t p = to_comedi(from_);
    double v = 0.0, x = 1.0;
    for (unsigned i = 0; i <= p.order; ++i) {
      v += p.coefficients[i] * x;
      x *= volts - p.expansion_origin;
    }
    if (!(v > 0.0)) return 0;
    if (v >= static_cast<double>(maxdata_)) return maxdata_;
    return std::min<std::uint32_t>(comedi_from_physical(volts, &p), maxdata_);
  }
  comedi_range r{min_V_, max_V_, UNIT_volt};
  return comedi_from_phys(volts, &r, maxdata_);  // rounds and clamps to [0, maxdata]
}

double Converter::to_volts(std::uint32_t code) const noexcept {
  code = std::min(code, maxdata_);
  double v;
  if (calibrated_) {
    const comedi_polynomial_t p = to_comedi(to_);
    v = comedi_to_physical(code, &p);
  } else {
    comedi_range r{min_V_, max_V_, UNIT_volt};
    v = comedi_to_phys(code, &r, maxdata_);  // NaN at 0 and maxdata with COMEDI_OOR_NAN
  }
  if (!std::isfinite(v)) v = code == 0 ? min_V_ : max_V_;
  return v;
}

double AmpScale::volts_for(double current_A) const noexcept {
  double v = offset_V;
  if (std::isfinite(current_A) && amps_per_volt != 0.0) v = offset_V + current_A / amps_per_volt;
  return std::clamp(v, min_V, max_V);
}

double AmpScale::current_for(double volts) const noexcept { return amps_per_volt * (volts - offset_V); }

}  // namespace gpt::daq
