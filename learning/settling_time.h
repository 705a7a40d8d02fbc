#pragma once
// The stabilisation time t_s of eq. (2.7) (seed L185-L187), which the seed
// does not define (A17 of the notes), measured from a task-space error
// e(t) >= 0 (m) sampled along a flight.
//
// The hard reading, "the time after which e stays within the band b", is a
// step function of the flight: an error that sits just inside the band
// settles at once, one just outside never does. Together with the time term
// of (2.7) it made TC three-valued (issue 23: every finite TC was < 0.0081
// or > 320). The graded reading softens the band edge over [b, b (1 + w)]:
//
//   t_s = max_k t_k · clamp((e_k - b) / (w b), 0, 1),
//
// a soft "last exit time" in which a sample counts fully outside b (1 + w),
// not at all inside b and in proportion in between. It is continuous in the
// samples, non-decreasing in every e_k and in the time the error takes to
// decay, never above the hard exit time of band b and never below that of
// band b (1 + w). w -> 0 is the hard reading.
//
//   learning::SettlingMeter m(0.01, 1.0);  // band 1 cm, graded up to 2 cm
//   for (k ...) m.Add(t[k], error[k]);
//   double ts = m.GradedTime();            // s
//   bool in_band = m.InBandAtEnd();

namespace sera::learning {

class SettlingMeter {
 public:
  // band_m > 0 (m), ramp >= 0 (a multiple of the band; 0 is the hard
  // reading). Throws std::invalid_argument otherwise.
  SettlingMeter(double band_m, double ramp);

  // One sample: time (s, non-decreasing) and error (m, finite, >= 0).
  // Throws std::invalid_argument for a non-finite or negative error.
  void Add(double t_s, double error_m);

  // The graded settling time (s): 0 when no sample ever left the band.
  double GradedTime() const { return graded_; }
  // The hard one: the last sample time outside the band (0 when none).
  double HardTime() const { return hard_; }
  // The last sample was inside the band.
  bool InBandAtEnd() const { return in_band_; }
  double band_m() const { return band_; }
  double ramp() const { return ramp_; }

 private:
  double band_;
  double ramp_;
  double graded_ = 0.0;
  double hard_ = 0.0;
  bool in_band_ = true;
};

}  // namespace sera::learning
