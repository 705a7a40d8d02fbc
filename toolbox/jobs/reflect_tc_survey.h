#pragma once
// The termination criterion TC (2.7) measured on real flights of the payload
// task (issue 23, item 2): `flights` seeded flights, each at a payload drawn
// uniformly from [payload_min, payload_max] and holding a random schedule of
// feed-forward levels (one to `max_segments` segments from uniformly drawn
// 0.1 s epochs on, each holding the level nearest the payload or, half of
// the time, a uniformly drawn level within 0.1 kg of it), flown without
// learning.
// Each flight is judged twice, independently:
//   - by TC with the task's settling band and ramp (what the strategy stops on);
//   - by the task's own requirement (L197: the object carried to B, the
//     quadrotor held at p_r), a crisp label that does not use TC: no failure,
//     and max(|p - p_r|, |p_e - p_er|) <= spec_band_m at every sample from
//     t_sr on. spec_band_m = 0.02 m was fixed before any measurement (the
//     band of the notes' A17).
// It also keeps, per flight, the graded settling time and TC for every
// (band, ramp) candidate, so that A17's band can be calibrated from one
// survey. Flight i draws stream StreamSeed(seed, i): results do not depend on
// the thread count.
//
//   toolbox::TcSurveySettings s;  s.flights = 300;
//   toolbox::TcSurveyResult r = toolbox::RunTcSurvey(s);
//   toolbox::TcSeparation sep = toolbox::SeparateByThreshold(r, s.termination.tc_threshold);

#include <cstdint>
#include <vector>

#include "sera/learning/termination_criterion.h"
#include "sera/toolbox/jobs/reflect_task.h"

namespace sera::toolbox {

struct TcSurveySettings {
  ReflectTaskSettings task;
  learning::TerminationParameters termination;  // c1, c2, TC_th, t_sr, time form; references from the task
  int flights = 300;             // >= 1
  double payload_min_kg = 0.0;   // >= 0
  double payload_max_kg = 0.35;  // >= payload_min_kg
  int max_segments = 4;          // >= 1
  double spec_band_m = 0.02;     // the task requirement's tolerance (m), > 0
  std::vector<double> bands_m = {0.005, 0.01, 0.0125, 0.015, 0.02};  // candidates, each > 0
  std::vector<double> ramps = {0.0, 0.5, 1.0};                       // candidates, each >= 0
  std::uint64_t seed = 1;
  int threads = 0;

  // Throws std::invalid_argument naming the option.
  void Validate() const;
};

struct TcSurveyFlight {
  int index = 0;
  double payload_kg = 0.0;
  std::vector<int> schedule;  // level index per decision epoch (held after the last)
  learning::TaskExecution execution;
  double tc = 0.0;                       // with the task's band and ramp (+inf: a failure)
  double max_error_after_ref_m = 0.0;    // max over t >= t_sr of the task-space error
  bool good = false;                     // the crisp task requirement
  // Per candidate, band-major: index b * ramps.size() + r.
  std::vector<double> graded_time_s;
  std::vector<double> candidate_tc;
};

struct TcSurveyResult {
  TcSurveySettings settings;
  std::vector<TcSurveyFlight> flights;
};

TcSurveyResult RunTcSurvey(const TcSurveySettings& settings);

// How TC <= threshold agrees with the crisp label over the survey's flights.
struct TcSeparation {
  double threshold = 0.0;
  int good_below = 0, good_above = 0;  // good flights with TC <= / > threshold
  int bad_below = 0, bad_above = 0;
  int crashed = 0;        // bad flights with TC = +inf (counted in bad_above)
  int distinct_finite = 0;  // distinct finite TC values (rounded to 4 significant digits)
  double accuracy() const;
};
TcSeparation SeparateByThreshold(const std::vector<TcSurveyFlight>& flights, double threshold,
                                 int candidate = -1);

}  // namespace sera::toolbox
