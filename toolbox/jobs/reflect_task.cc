#include "sera/toolbox/jobs/reflect_task.h"

#include "sera/models/angles.h"
#include "sera/models/field_error.h"
#include "sera/toolbox/io/csv_table.h"
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sera/learning/settling_time.h"
#include "sera/models/aerial_manipulator.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/pid_gains.h"

namespace sera::toolbox {
namespace {
using models::kDeg;

using models::FailWith;
using models::FieldGot;

constexpr int kTaskLinks = 3;

models::AerialManipulatorParameters WithPayload(double payload_kg) {
  models::AerialManipulatorParameters p = models::AerialManipulatorParameters::Seed();
  p.payload_kg = payload_kg;
  return p;
}

}  // namespace

tuning::Scenario TaskScenario(double duration_s) {
  tuning::Scenario s = tuning::Scenario::Seed(kTaskLinks);
  const Eigen::Vector3d p_r = TaskPositionReference();
  s.duration_s = duration_s;
  s.initial_q.head<3>() = p_r;
  for (int a = 0; a < 3; ++a) s.position_reference[a] = {p_r[a], 0.0, 0.0, 0.0};
  s.yaw_reference = {};
  return s;
}

tuning::PidGains TaskGains(const ReflectTaskSettings& settings) {
  if (settings.gain_vector.size() == 0) return tuning::PidGains::Named(settings.gains, kTaskLinks);
  return tuning::PidGains::FromVector(settings.gain_vector);
}

Eigen::Vector3d TaskPositionReference() { return {0.0, 0.0, 0.3}; }

Eigen::Vector3d TaskEndEffectorReference() {
  const models::AerialManipulator<double> geometry(WithPayload(0.0));
  const tuning::Scenario s = TaskScenario(1.0);
  Eigen::VectorXd q = s.initial_q;
  q.tail(kTaskLinks) = s.joint_reference_rad;
  return geometry.EndEffectorPosition(q);
}

void ReflectTaskSettings::Validate() const {
  if (!(duration_s > 0.0 && duration_s <= 3600.0)) {
    throw std::invalid_argument(FieldGot("--duration", "(0, 3600] s", duration_s));
  }
  try {  // whole samples, checked before any flight
    TaskScenario(duration_s).Validate(kTaskLinks);
  } catch (const std::invalid_argument& e) {
    // The task's scenario names its own field; the user wrote --duration.
    const std::string field = "scenario.duration_s", what = e.what();
    throw std::invalid_argument(what.rfind(field, 0) == 0 ? "--duration" + what.substr(field.size()) : what);
  }
  if (decision_period_samples < 0 || decision_period_samples > 100000) {
    throw std::invalid_argument(FieldGot("--decision-period", "0..100000 samples (0: one decision per task)",
                                         decision_period_samples));
  }
  if (levels.empty()) throw std::invalid_argument("--levels: expected at least one level (kg)");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (!std::isfinite(levels[i]) || levels[i] < 0.0 || levels[i] > 10.0) {
      throw std::invalid_argument(FieldGot("--levels", "levels in [0, 10] kg", levels[i]));
    }
    if (i > 0 && !(levels[i] > levels[i - 1])) {
      throw std::invalid_argument(FieldGot("--levels", "strictly increasing levels (above the previous " + FormatDouble(levels[i - 1]) + ")",
                                      levels[i]));
    }
  }
  if (!(position_band_m > 0.0 && std::isfinite(position_band_m))) {
    throw std::invalid_argument(FieldGot("--settle-band", "> 0 m", position_band_m));
  }
  if (!(settle_ramp >= 0.0 && std::isfinite(settle_ramp))) {
    throw std::invalid_argument(FieldGot("--settle-ramp", ">= 0 (a multiple of the band)", settle_ramp));
  }
  std::string why;
  if (!reward.IsValid(&why)) throw std::invalid_argument(why);
  if (!avi.IsValid(&why)) throw std::invalid_argument(why);
  if (gain_vector.size() == 0) {
    try {
      tuning::PidGains::Named(gains, kTaskLinks);
    } catch (const std::invalid_argument& e) {  // it names the YAML key; here the option is --gains
      throw std::invalid_argument("--" + std::string(e.what()));
    }
  } else if (gain_vector.size() != 3 * (6 + kTaskLinks) || !gain_vector.allFinite()) {
    throw std::invalid_argument("gain_vector: expected " + std::to_string(3 * (6 + kTaskLinks)) + " finite gains");
  }
}

// What one flight measured.
struct PayloadReflectionTask::Flight {
  bool failed = false;
  learning::TaskExecution execution;
  std::vector<ObservedTransition> observed;  // what a learning flight taught the AVI
};

namespace {

// The undiscounted return of a learning flight: the sum of what it taught.
double ReturnOf(const std::vector<ObservedTransition>& observed) {
  double sum = 0.0;
  for (const ObservedTransition& t : observed) sum += t.reward;
  return sum;
}

// One sample of the task relative to its goal, from the measured state.
learning::PayloadTaskState TaskState(const models::AerialManipulator<double>& geometry, const Eigen::VectorXd& q,
                                     const Eigen::VectorXd& qd, const Eigen::Vector3d& p_r,
                                     const Eigen::Vector3d& p_er) {
  const Eigen::Vector3d p = q.head<3>();
  const Eigen::Vector3d pe = geometry.EndEffectorPosition(q);
  const Eigen::Vector3d ped = geometry.EndEffectorVelocity(q, qd);
  learning::PayloadTaskState s;
  for (int a = 0; a < 3; ++a) {
    s.position_error_m[a] = p[a] - p_r[a];
    s.velocity_mps[a] = qd[a];
    s.end_effector_error_m[a] = pe[a] - p_er[a];
    s.end_effector_velocity_mps[a] = ped[a];
  }
  s.altitude_m = p[2];
  s.roll_rad = q[3];
  s.pitch_rad = q[4];
  return s;
}

// The tactical level over the operational one: every decision epoch the MDP
// picks a level a and the PID's nominal payload becomes levels[a]
// (CascadedPidController::SetNominalPayload keeps the integrators and the
// previous tilt references, so the loop continues smoothly).
class AdjustingController final : public tuning::Controller {
 public:
  AdjustingController(const ReflectTaskSettings& settings, const tuning::Scenario& scenario,
                      learning::LinearFittedQ& avi, learning::Rng* explore, bool learn,
                      FlightSeries* series, const std::vector<int>* schedule)
      : settings_(settings), scenario_(scenario), avi_(avi), explore_(explore), learn_(learn),
        series_(series), schedule_(schedule), settling_(settings.position_band_m, settings.settle_ramp),
        geometry_(WithPayload(0.0)), p_r_(TaskPositionReference()),
        p_er_(TaskEndEffectorReference()),
        pid_(TaskGains(settings), WithPayload(settings.levels[0]),
             tuning::CascadedPidOptions{}) {
    samples_ = scenario.num_samples();
    ts_ = scenario.sample_time_s;
    period_ = settings.DecisionPeriod(samples_);
  }

  void Reset() override { pid_.Reset(); }
  std::string Name() const override { return "avi-adjusted-pid"; }

  tuning::ControlCommand Update(const tuning::ControllerInput& in) override {
    const Eigen::VectorXd& q = in.q;
    const Eigen::VectorXd& qd = in.qd;
    const double t = in.t;
    const Eigen::Vector3d p = q.head<3>();
    const Eigen::Vector3d pe = geometry_.EndEffectorPosition(q);
    const learning::PayloadTaskState s = TaskState(geometry_, q, qd, p_r_, p_er_);
    const double r = learning::PayloadReward(s, settings_.reward);
    const bool failure = learning::IsPayloadFailure(s, r, settings_.reward);
    const bool tilted = std::abs(s.roll_rad) > settings_.reward.max_tilt_rad ||
                        std::abs(s.pitch_rad) > settings_.reward.max_tilt_rad;
    Measure(in, p, pe, failure);

    const std::vector<double> f = learning::PayloadFeatures(s, settings_.reward);
    const bool last = in.k >= samples_;
    if (in.k > 0) epoch_reward_ += r;
    if (in.k > 0 && (failure || last || in.k % period_ == 0)) {
      if (learn_ && !previous_features_.empty()) Learn(previous_features_, action_, epoch_reward_, f, failure || last);
      epoch_reward_ = 0.0;
    }
    if (failure) failed_ = true;
    if (tilted) tilted_ = true;
    // A learning episode ends at its first failure, an execution at a tilt
    // beyond the limit: the flight loop stops after this sample.
    if (failure && (learn_ || tilted)) stop_ = true;
    if (stop_) return pid_.Update(in);
    if (in.k % period_ == 0) {
      const int next = schedule_ ? ScheduledLevel(in.k / period_)
                       : explore_ ? avi_.Act(f, *explore_) : avi_.Greedy(f);
      if (next != applied_) {
        pid_.SetNominalPayload(settings_.levels[next]);
        applied_ = next;
      }
      action_ = next;
      previous_features_ = f;
      if (!learn_) decisions_.push_back({f, next});
    }
    tuning::ControlCommand out = pid_.Update(in);
    if (series_) {
      series_->t.push_back(t);
      series_->eta1.push_back(q[6]);
      series_->z.push_back(p[2]);
      series_->level.push_back(settings_.levels[action_]);
      series_->error.push_back(std::max((p - p_r_).norm(), (pe - p_er_).norm()));
    }
    return out;
  }

  // After the flight: a divergence the controller did not see (the
  // simulator's own limits) is a failure too; its pending transition ends
  // with the floor's penalty, which r(s) would not otherwise charge.
  void Finish(bool diverged) {
    if (diverged && !failed_) {
      failed_ = true;
      tilted_ = true;
      if (learn_ && !previous_features_.empty()) {
        Learn(previous_features_, action_, epoch_reward_ + settings_.reward.beta3 * settings_.reward.r3_value,
              previous_features_, true);
      }
    }
  }

  bool failed() const { return failed_; }
  bool stop_requested() const { return stop_; }
  // Every decision of a greedy flight: the features it saw and the level it chose.
  std::vector<GreedyDecision>& decisions() { return decisions_; }

  learning::TaskExecution Execution() const {
    learning::TaskExecution e;
    e.reading.max_abs_roll_rad = max_roll_;
    e.reading.max_abs_pitch_rad = max_pitch_;
    e.reading.cog_change_m = max_displacement_;
    if (settings_.end_effector_change == EndEffectorChange::kBodyTravel) {
      e.reading.end_effector_change_m = (last_pe_body_ - first_pe_body_).norm();
    } else {
      e.reading.end_effector_change_m =
          std::max(0.0, (first_pe_ - p_er_).norm() - (last_pe_ - p_er_).norm());
    }
    for (int a = 0; a < 3; ++a) {
      e.outcome.end_effector_m[a] = last_pe_[a];
      e.outcome.position_m[a] = last_p_[a];
      e.outcome.attitude_rad[a] = last_attitude_[a];
    }
    e.outcome.settled = !failed_ && settling_.InBandAtEnd();
    e.outcome.settling_time_s = settling_.GradedTime();
    e.outcome.crashed = failed_;
    // A flight cut short has a smaller ITSE: it scores 0, never more.
    e.outcome.performance = tilted_ || (failed_ && learn_) || itse_ <= 0.0 ? 0.0 : 100.0 / itse_;
    return e;
  }

  // Every transition the flight taught the AVI, in order.
  std::vector<ObservedTransition>& observed() { return observed_; }

 private:
  void Learn(const std::vector<double>& f, int a, double reward, const std::vector<double>& next, bool end) {
    avi_.Observe(f, a, reward, next, end);
    observed_.push_back({f, a, reward, next, end});
  }

  int ScheduledLevel(int epoch) const {
    const std::vector<int>& s = *schedule_;
    return s[std::min<std::size_t>(static_cast<std::size_t>(epoch), s.size() - 1)];
  }

  // Extremes, settling and ITSE (positions in m, angles in degrees, A23).
  void Measure(const tuning::ControllerInput& in, const Eigen::Vector3d& p, const Eigen::Vector3d& pe,
               bool failure) {
    const Eigen::VectorXd& q = in.q;
    max_roll_ = std::max(max_roll_, std::abs(q[3]));
    max_pitch_ = std::max(max_pitch_, std::abs(q[4]));
    max_displacement_ = std::max(max_displacement_, (p - p_r_).norm());
    const Eigen::Matrix3d rotation = models::EulerZyxRotation(q[3], q[4], q[5]);
    const Eigen::Vector3d pe_body = rotation.transpose() * (pe - p);
    if (in.k == 0) {
      first_pe_body_ = pe_body;
      first_pe_ = pe;
    }
    last_pe_body_ = pe_body;
    last_pe_ = pe;
    last_p_ = p;
    last_attitude_ = q.segment<3>(3);
    settling_.Add(in.t, std::max((p - p_r_).norm(), (pe - p_er_).norm()));
    if (failure && learn_) return;
    double e2 = (p - p_r_).squaredNorm();
    for (int a = 3; a < 6; ++a) e2 += (q[a] / kDeg) * (q[a] / kDeg);
    for (int i = 0; i < kTaskLinks; ++i) {
      const double e = (scenario_.joint_reference_rad[i] - q[6 + i]) / kDeg;
      e2 += e * e;
    }
    itse_ += in.t * e2 * ts_;
  }

  const ReflectTaskSettings& settings_;
  const tuning::Scenario& scenario_;
  learning::LinearFittedQ& avi_;
  learning::Rng* explore_;
  bool learn_;
  FlightSeries* series_;
  const std::vector<int>* schedule_;
  learning::SettlingMeter settling_;
  models::AerialManipulator<double> geometry_;
  Eigen::Vector3d p_r_, p_er_;
  tuning::CascadedPidController pid_;
  int applied_ = 0;  // the level the PID's nominal model holds
  int samples_ = 0;
  int period_ = 5;
  double ts_ = 0.02;
  std::vector<ObservedTransition> observed_;

  int action_ = 0;
  std::vector<double> previous_features_;
  double epoch_reward_ = 0.0;
  bool failed_ = false;
  bool stop_ = false;
  bool tilted_ = false;  // physically unstable (or the simulator diverged): the flight was cut short
  double max_roll_ = 0.0, max_pitch_ = 0.0, max_displacement_ = 0.0;
  Eigen::Vector3d first_pe_body_ = Eigen::Vector3d::Zero(), last_pe_body_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d first_pe_ = Eigen::Vector3d::Zero(), last_pe_ = Eigen::Vector3d::Zero(), last_p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_attitude_ = Eigen::Vector3d::Zero();
  double itse_ = 0.0;
  std::vector<GreedyDecision> decisions_;
};

}  // namespace

PayloadReflectionTask::PayloadReflectionTask(const ReflectTaskSettings& settings, double payload_kg)
    : settings_(settings),
      payload_kg_(payload_kg),
      scenario_(TaskScenario(settings.duration_s)),
      avi_(learning::PayloadFeatureCount(settings.reward), static_cast<int>(settings.levels.size()),
           settings.avi) {
  settings_.Validate();
  saved_ = avi_.weights();
  SetPayload(payload_kg);
}

PayloadReflectionTask::~PayloadReflectionTask() = default;

void PayloadReflectionTask::SetPayload(double payload_kg) {
  if (!(std::isfinite(payload_kg) && payload_kg >= 0.0 && payload_kg <= 10.0)) {
    throw std::invalid_argument(FieldGot("payload", "[0, 10] kg", payload_kg));
  }
  payload_kg_ = payload_kg;
  greedy_cache_ = {};
  episode_memo_.assign(settings_.levels.size(), EpisodeMemo{});
  simulator_ = std::make_unique<tuning::ClosedLoopSimulator>(WithPayload(payload_kg), tuning::PlantOptions{},
                                                             scenario_, tuning::SimulationOptions{});
}

learning::TerminationParameters PayloadReflectionTask::Termination() const {
  learning::TerminationParameters p;
  const Eigen::Vector3d p_r = TaskPositionReference(), p_er = TaskEndEffectorReference();
  for (int a = 0; a < 3; ++a) {
    p.position_ref_m[a] = p_r[a];
    p.end_effector_ref_m[a] = p_er[a];
  }
  return p;
}

PayloadReflectionTask::Flight PayloadReflectionTask::Fly(learning::Rng* explore, bool learn,
                                                         FlightSeries* series,
                                                         const std::vector<int>* schedule) {
  AdjustingController controller(settings_, scenario_, avi_, explore, learn, series, schedule);
  tuning::ClosedLoopStepper loop(*simulator_, controller, /*record_trajectory=*/false);
  tuning::StepStatus status = tuning::StepStatus::kRunning;
  while (status == tuning::StepStatus::kRunning && !controller.stop_requested()) status = loop.Step();
  const bool diverged = status == tuning::StepStatus::kDiverged || status == tuning::StepStatus::kIntegratorFailed;
  controller.Finish(diverged);
  if (learn) avi_.EndEpisode();
  Flight flight{controller.failed(), controller.Execution(), std::move(controller.observed())};
  if (!learn && schedule == nullptr) {
    greedy_cache_.valid = true;
    greedy_cache_.decisions = std::move(controller.decisions());
    greedy_cache_.execution = flight.execution;
  }
  return flight;
}

bool PayloadReflectionTask::GreedyCacheHolds() const {
  if (!greedy_cache_.valid) return false;
  for (const GreedyDecision& d : greedy_cache_.decisions) {
    if (avi_.Greedy(d.features) != d.action) return false;
  }
  return true;
}

long long PayloadReflectionTask::Pretrain(long long max_episodes, learning::Rng& rng) {
  // "Designed for" the current payload: before any data the greedy policy
  // holds the level nearest to it (a tie-break of 1e-9 in its bias), and
  // AVI refines from there.
  if (settings_.reward.bias_feature && avi_.weights().isZero(0.0)) {
    int nearest = 0;
    for (int a = 0; a < static_cast<int>(settings_.levels.size()); ++a) {
      if (std::abs(settings_.levels[a] - payload_kg_) < std::abs(settings_.levels[nearest] - payload_kg_)) nearest = a;
    }
    Eigen::MatrixXd w = avi_.weights();
    w(nearest, 0) = 1e-9;
    avi_.SetWeights(w);
  }
  BeginLearning();
  long long e = 0;
  while (e < max_episodes) {
    ++e;
    RunEpisode(rng);
    if (avi_.Converged()) break;
  }
  return e;
}

void PayloadReflectionTask::BeginLearning() {
  avi_.ResetConvergence();
  if (!settings_.clear_replay_on_change) return;
  avi_.ClearReplay();
  if (SingleDecision()) ReseekOptimistically();
}

void PayloadReflectionTask::ReseekOptimistically() {
  // The old situation's values do not hold in the new one: an untried level
  // kept its old value, which could stay below the value of a level that
  // never settles here, and then it was tried only by ε (issue 23: 1 run
  // in 3 at 0.3 kg found the matched level after 241 of 300 episodes).
  // Every level is re-valued from 0, which is optimistic (r(s) <= 0), so
  // each is flown once before the greedy policy settles on the best; a tie
  // of 1e-9 per level of distance makes the search start at the current
  // level and move outward.
  const int current = avi_.Greedy(InitialFeatures());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(avi_.num_actions(), avi_.num_features());
  if (settings_.reward.bias_feature) {
    for (int a = 0; a < avi_.num_actions(); ++a) w(a, 0) = -1e-9 * std::abs(a - current);
  }
  avi_.SetWeights(w);
}

bool PayloadReflectionTask::SingleDecision() const {
  return settings_.DecisionPeriod(scenario_.num_samples()) > scenario_.num_samples();
}

std::vector<double> PayloadReflectionTask::InitialFeatures() const {
  const models::AerialManipulator<double> geometry(WithPayload(0.0));
  const Eigen::VectorXd& qd = scenario_.initial_qd;
  return learning::PayloadFeatures(
      TaskState(geometry, scenario_.initial_q, qd, TaskPositionReference(), TaskEndEffectorReference()),
      settings_.reward);
}

learning::EpisodeResult PayloadReflectionTask::RunEpisode(learning::Rng& rng) {
  if (!SingleDecision()) {
    const Flight flight = Fly(&rng, /*learn=*/true, nullptr);
    return {flight.failed, ReturnOf(flight.observed)};
  }
  // The one decision, drawn exactly as the flight's controller would draw it at k = 0.
  const int a = avi_.Act(InitialFeatures(), rng);
  EpisodeMemo& memo = episode_memo_[a];
  if (memo.valid && settings_.replay_single_decision_flights) {
    for (const ObservedTransition& t : memo.observed) avi_.Observe(t.features, t.action, t.reward, t.next_features, t.end);
    avi_.EndEpisode();
    ++episode_reuses_;
    return {memo.failed, ReturnOf(memo.observed)};
  }
  const std::vector<int> schedule = {a};
  Flight flight = Fly(nullptr, /*learn=*/true, nullptr, &schedule);
  memo = {true, flight.failed, std::move(flight.observed)};
  return {memo.failed, ReturnOf(memo.observed)};
}

learning::TaskExecution PayloadReflectionTask::ExecuteGreedy() { return ExecuteGreedy(nullptr); }

learning::TaskExecution PayloadReflectionTask::ExecuteGreedy(FlightSeries* series) {
  // The greedy flight is a function of its decisions alone: if the current
  // weights pick the same level at every decision state of the last greedy
  // flight in this situation, they fly it again sample for sample (by
  // induction over the epochs), so its execution is reused, not re-flown.
  if (series == nullptr && GreedyCacheHolds()) {
    ++greedy_reuses_;
    return greedy_cache_.execution;
  }
  ++greedy_flights_;
  return Fly(nullptr, /*learn=*/false, series).execution;
}

learning::TaskExecution PayloadReflectionTask::ExecuteSchedule(const std::vector<int>& schedule,
                                                               FlightSeries* series) {
  if (schedule.empty()) throw std::invalid_argument("schedule: expected at least one level index");
  for (int a : schedule) {
    if (a < 0 || a >= static_cast<int>(settings_.levels.size())) {
      throw std::invalid_argument("schedule: level index " + std::to_string(a) + " outside [0, " +
                                  std::to_string(settings_.levels.size() - 1) + "]");
    }
  }
  return Fly(nullptr, /*learn=*/false, series, &schedule).execution;
}

}  // namespace sera::toolbox
