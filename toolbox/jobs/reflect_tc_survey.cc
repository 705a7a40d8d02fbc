#include "sera/toolbox/jobs/reflect_tc_survey.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>

#include "sera/learning/random.h"
#include "sera/learning/settling_time.h"
#include "sera/models/field_error.h"
#include "sera/solvers/thread_count.h"

namespace sera::toolbox {
namespace {

using models::FieldGot;

constexpr int kSurveyEpochSamples = 5;  // 0.1 s at the task's 0.02 s

// A level for a payload: half of the draws the grid level nearest to it
// (what a learner that has found the payload holds), the others uniform
// over the levels within 0.1 kg of it (what it tries on the way); a level
// far from the payload only crashes or never settles, and the survey is
// about the outcomes in between.
int DrawLevel(learning::Rng& rng, const std::vector<double>& levels, double payload_kg) {
  int nearest = 0;
  std::vector<int> near;
  for (int a = 0; a < static_cast<int>(levels.size()); ++a) {
    if (std::abs(levels[a] - payload_kg) < std::abs(levels[nearest] - payload_kg)) nearest = a;
    if (std::abs(levels[a] - payload_kg) <= 0.1 + 1e-12) near.push_back(a);
  }
  if (near.empty() || rng.Bernoulli(0.5)) return nearest;
  return near[rng.UniformInt(static_cast<int>(near.size()))];
}

// A random schedule: 1..max_segments segments, the first from epoch 0, the
// others from uniformly drawn epochs, each holding a drawn level.
std::vector<int> DrawSchedule(learning::Rng& rng, int epochs, const std::vector<double>& levels, double payload_kg,
                              int max_segments) {
  const int segments = 1 + rng.UniformInt(max_segments);
  std::vector<int> starts = {0};
  for (int s = 1; s < segments; ++s) starts.push_back(rng.UniformInt(epochs));
  std::sort(starts.begin(), starts.end());
  std::vector<int> schedule(epochs, 0);
  for (std::size_t s = 0; s < starts.size(); ++s) {
    const int level = DrawLevel(rng, levels, payload_kg);
    for (int j = starts[s]; j < epochs; ++j) schedule[j] = level;
  }
  return schedule;
}

// TC of `outcome` with t_s replaced by the graded time of (band, ramp) on `series`.
double CandidateTc(const learning::TaskExecution& e, const FlightSeries& series, double band, double ramp,
                   const learning::TerminationParameters& p, double* graded) {
  learning::SettlingMeter meter(band, ramp);
  for (std::size_t k = 0; k < series.t.size(); ++k) meter.Add(series.t[k], series.error[k]);
  *graded = meter.GradedTime();
  learning::TaskOutcome o = e.outcome;
  o.settling_time_s = meter.GradedTime();
  return learning::TerminationCriterion(o, p);
}

TcSurveyFlight FlySurveyFlight(const TcSurveySettings& s, int i) {
  learning::Rng rng(learning::StreamSeed(s.seed, static_cast<std::uint64_t>(i)));
  TcSurveyFlight f;
  f.index = i;
  f.payload_kg = s.payload_min_kg + (s.payload_max_kg - s.payload_min_kg) * rng.Uniform01();
  // Schedules switch on 0.1 s epochs whatever the learner's epoch is.
  ReflectTaskSettings flown = s.task;
  flown.decision_period_samples = kSurveyEpochSamples;
  PayloadReflectionTask task(flown, f.payload_kg);
  const int epochs = TaskScenario(s.task.duration_s).num_samples() / kSurveyEpochSamples + 1;
  f.schedule = DrawSchedule(rng, epochs, s.task.levels, f.payload_kg, s.max_segments);
  FlightSeries series;
  f.execution = task.ExecuteSchedule(f.schedule, &series);
  learning::TerminationParameters p = s.termination;
  const learning::TerminationParameters refs = task.Termination();
  p.position_ref_m = refs.position_ref_m;
  p.end_effector_ref_m = refs.end_effector_ref_m;
  f.tc = learning::TerminationCriterion(f.execution.outcome, p);
  // A flight cut short by a tilt has no samples after t_sr: it fails the requirement anyway.
  bool reached_end = !series.t.empty() && series.t.back() >= s.task.duration_s - 1e-9;
  for (std::size_t k = 0; k < series.t.size(); ++k) {
    if (series.t[k] >= p.settling_time_ref_s) f.max_error_after_ref_m = std::max(f.max_error_after_ref_m, series.error[k]);
  }
  f.good = !f.execution.outcome.crashed && reached_end && f.max_error_after_ref_m <= s.spec_band_m;
  for (double band : s.bands_m) {
    for (double ramp : s.ramps) {
      double graded = 0.0;
      f.candidate_tc.push_back(CandidateTc(f.execution, series, band, ramp, p, &graded));
      f.graded_time_s.push_back(graded);
    }
  }
  return f;
}

}  // namespace

void TcSurveySettings::Validate() const {
  task.Validate();
  std::string why;
  if (!termination.IsValid(&why)) throw std::invalid_argument(why);
  if (flights < 1 || flights > 1000000) throw std::invalid_argument(FieldGot("--flights", "1..1000000", flights));
  if (!(payload_min_kg >= 0.0 && payload_max_kg >= payload_min_kg && payload_max_kg <= 10.0)) {
    throw std::invalid_argument(FieldGot("--survey-payloads", "0 <= min <= max <= 10 kg", payload_max_kg));
  }
  if (max_segments < 1) throw std::invalid_argument(FieldGot("--survey-segments", ">= 1", max_segments));
  if (!(spec_band_m > 0.0 && std::isfinite(spec_band_m))) {
    throw std::invalid_argument(FieldGot("--spec-band", "> 0 m", spec_band_m));
  }
  for (double b : bands_m) {
    if (!(b > 0.0 && std::isfinite(b))) throw std::invalid_argument(FieldGot("survey bands", "> 0 m", b));
  }
  for (double r : ramps) {
    if (!(r >= 0.0 && std::isfinite(r))) throw std::invalid_argument(FieldGot("survey ramps", ">= 0", r));
  }
  if (!solvers::ValidThreadCount(threads)) throw std::invalid_argument(solvers::ThreadCountError("--threads", threads));
}

TcSurveyResult RunTcSurvey(const TcSurveySettings& settings) {
  settings.Validate();
  TcSurveyResult r;
  r.settings = settings;
  r.flights.resize(settings.flights);
  std::exception_ptr error;
  std::mutex guard;
  const int threads = settings.threads > 0 ? settings.threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads)
  for (int i = 0; i < settings.flights; ++i) {
    try {
      r.flights[i] = FlySurveyFlight(settings, i);
    } catch (...) {
      std::lock_guard<std::mutex> lock(guard);
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return r;
}

double TcSeparation::accuracy() const {
  const int n = good_below + good_above + bad_below + bad_above;
  return n == 0 ? 0.0 : static_cast<double>(good_below + bad_above) / n;
}

TcSeparation SeparateByThreshold(const std::vector<TcSurveyFlight>& flights, double threshold, int candidate) {
  TcSeparation s;
  s.threshold = threshold;
  std::set<double> distinct;
  for (const TcSurveyFlight& f : flights) {
    const double tc = candidate < 0 ? f.tc : f.candidate_tc.at(static_cast<std::size_t>(candidate));
    const bool below = tc <= threshold;
    if (f.good) {
      (below ? s.good_below : s.good_above) += 1;
    } else {
      (below ? s.bad_below : s.bad_above) += 1;
      if (std::isinf(tc)) ++s.crashed;
    }
    if (std::isfinite(tc)) {
      const double scale = tc == 0.0 ? 1.0 : std::pow(10.0, std::floor(std::log10(std::abs(tc))) - 3);
      distinct.insert(std::round(tc / scale) * scale);
    }
  }
  s.distinct_finite = static_cast<int>(distinct.size());
  return s;
}

}  // namespace sera::toolbox
