#include "sera/learning/settling_time.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sera/models/field_error.h"

namespace sera::learning {

SettlingMeter::SettlingMeter(double band_m, double ramp) : band_(band_m), ramp_(ramp) {
  if (!(std::isfinite(band_m) && band_m > 0.0)) {
    throw std::invalid_argument(models::FieldGot("settle_band", "> 0 m", band_m));
  }
  if (!(std::isfinite(ramp) && ramp >= 0.0)) {
    throw std::invalid_argument(models::FieldGot("settle_ramp", ">= 0 (a multiple of the band)", ramp));
  }
}

void SettlingMeter::Add(double t_s, double error_m) {
  if (!(std::isfinite(error_m) && error_m >= 0.0) || !std::isfinite(t_s)) {
    throw std::invalid_argument("settling: expected a finite time and a finite error >= 0");
  }
  in_band_ = error_m <= band_;
  if (in_band_) return;
  hard_ = std::max(hard_, t_s);
  // Outside the band: the share of the ramp crossed (1 beyond it, and for
  // the hard reading).
  const double share = ramp_ > 0.0 ? std::min(1.0, (error_m - band_) / (ramp_ * band_)) : 1.0;
  graded_ = std::max(graded_, t_s * share);
}

}  // namespace sera::learning
