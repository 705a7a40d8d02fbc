#include "sera/tuning/pid_tuning_problem.h"

#include "sera/tuning/loop_goals.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include <omp.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/lane_flights.h"

namespace sera::tuning {

const char* ObjectiveColumn(TuningObjective objective) {
  switch (objective) {
    case TuningObjective::kG1: return "g1";
    case TuningObjective::kG2: return "g2";
    case TuningObjective::kOvershootLink1: return "overshoot1_deg";
  }
  return "unknown";
}

std::vector<TuningObjective> ParseObjectives(const std::string& text) {
  if (text == "g1,g2") return {TuningObjective::kG1, TuningObjective::kG2};
  if (text == "g1,g2,overshoot1")
    return {TuningObjective::kG1, TuningObjective::kG2, TuningObjective::kOvershootLink1};
  throw std::invalid_argument("--objectives: expected g1,g2 or g1,g2,overshoot1, got '" + text + "'");
}

const char* ToString(NoiseStatistic statistic) {
  switch (statistic) {
    case NoiseStatistic::kMean: return "mean";
    case NoiseStatistic::kP90: return "p90";
    case NoiseStatistic::kMax: return "max";
  }
  return "unknown";
}

NoiseStatistic ParseNoiseStatistic(const std::string& name, const std::string& field) {
  if (name == "mean") return NoiseStatistic::kMean;
  if (name == "p90") return NoiseStatistic::kP90;
  if (name == "max") return NoiseStatistic::kMax;
  throw std::invalid_argument(field + ": expected mean, p90 or max, got '" + name + "'");
}

double ApplyNoiseStatistic(NoiseStatistic statistic, std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("noise statistic: no values");
  switch (statistic) {
    case NoiseStatistic::kMean: {
      double sum = 0.0;
      for (double v : values) sum += v;
      return sum / static_cast<double>(values.size());
    }
    case NoiseStatistic::kP90: {
      std::sort(values.begin(), values.end());
      // Nearest rank: the smallest value with at least 90 % of them at or below it.
      const size_t rank = (9 * values.size() + 9) / 10;  // ceil(0.9 N)
      return values[rank - 1];
    }
    case NoiseStatistic::kMax: return *std::max_element(values.begin(), values.end());
  }
  return values.front();
}

PidTuningProblem::PidTuningProblem(ClosedLoopSimulator simulator,
                                   models::AerialManipulatorParameters nominal_model,
                                   CascadedPidOptions controller_options, PidTuningOptions options)
    : controller_options_(controller_options), options_(std::move(options)) {
  plants_.push_back({"nominal", std::move(simulator), std::move(nominal_model)});
  Initialise();
}

PidTuningProblem::PidTuningProblem(std::vector<PlantCase> plants, CascadedPidOptions controller_options,
                                   PidTuningOptions options)
    : plants_(std::move(plants)), controller_options_(controller_options), options_(std::move(options)) {
  Initialise();
}

void PidTuningProblem::set_lanes(int lanes) {
  if (lanes < -1 || lanes > 64)
    throw std::invalid_argument("lanes: expected 0..64 (or -1, the default), got " + std::to_string(lanes));
  lanes_ = lanes < 0 ? LaneFlights::DefaultLanes() : lanes;
  lanes_chosen_ = lanes >= 0;
}

void PidTuningProblem::Initialise() {
  if (plants_.empty()) throw std::invalid_argument("tuning.plants: expected at least one plant");
  const int lanes = plants_.front().simulator.options().lanes;
  lanes_ = lanes < 0 ? LaneFlights::DefaultLanes() : lanes;
  lanes_chosen_ = lanes >= 0;
  const int links = plants_.front().simulator.plant().num_links();
  for (const PlantCase& p : plants_) {
    if (p.simulator.plant().num_links() != links || p.nominal_model.num_links() != links)
      throw std::invalid_argument("tuning.plants: plant '" + p.name + "' has another number of links than the first (" +
                                  std::to_string(links) + ")");
    nominal_dynamics_.push_back(std::make_shared<const models::FixedLinkDynamics>(p.nominal_model));
  }
  const int realisations = options_.noise_realisations;
  if (realisations < 1 || realisations > kMaxNoiseRealisations)
    throw std::invalid_argument("tuning.noise_realisations: expected 1.." + std::to_string(kMaxNoiseRealisations) +
                                ", got " + std::to_string(realisations));
  if (plants_.size() % realisations != 0)
    throw std::invalid_argument("tuning.noise_realisations: " + std::to_string(plants_.size()) +
                                " plant cases are not whole blocks of " + std::to_string(realisations));
  const int n = 3 * plants_.front().simulator.plant().dofs();
  lower_ = options_.lower_bounds.size() ? options_.lower_bounds : Eigen::VectorXd::Zero(n);
  upper_ = options_.upper_bounds.size() ? options_.upper_bounds : Eigen::VectorXd::Constant(n, 50.0);
  if (lower_.size() != n || upper_.size() != n)
    throw std::invalid_argument("tuning bounds: expected " + std::to_string(n) + " values per bound");
  const auto names = PidGains::GainNames(links);
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(lower_[i]) && std::isfinite(upper_[i]) && lower_[i] >= 0.0 && lower_[i] <= upper_[i]))
      throw std::invalid_argument("tuning bounds of " + names[i] + ": expected 0 <= lower <= upper, got [" +
                                  std::to_string(lower_[i]) + ", " + std::to_string(upper_[i]) + "]");
  }
  goals_ = options_.goals;
  if (goals_.empty()) {
    if (options_.objectives.empty()) throw std::invalid_argument("tuning objectives: none given");
    const bool overshoot = std::find(options_.objectives.begin(), options_.objectives.end(),
                                     TuningObjective::kOvershootLink1) != options_.objectives.end();
    for (TuningObjective o : options_.objectives) {
      if (o == TuningObjective::kG1) goals_.push_back(SeedGoals(false)[0]);
      if (o == TuningObjective::kG2) goals_.push_back(SeedGoals(false)[1]);
      if (o == TuningObjective::kOvershootLink1) goals_.push_back(SeedGoals(overshoot).back());
    }
  }
  for (size_t i = 0; i < goals_.size(); ++i) {
    goals_[i].Validate(links, "tuning.goals[" + std::to_string(i) + "]");
    (goals_[i].hard ? hard_ : soft_).push_back(static_cast<int>(i));
  }
  if (soft_.empty()) throw std::invalid_argument("tuning.goals: expected at least one soft goal (an objective)");
  context_.scales = options_.scales.error.size() ? options_.scales
                                                 : NormalisationScales::Default(plants_.front().simulator.plant(),
                                                                                 plants_.front().simulator.plant_options());
  std::string why;
  if (!context_.scales.IsValid(links, &why)) throw std::invalid_argument(why);
  context_.sample_time_s = plants_.front().simulator.scenario().sample_time_s;
  context_.tracking_threshold_m = plants_.front().simulator.options().metrics.tracking_threshold_m;
  // Fail now, not in a worker thread, when a nominal model is wrong.
  for (const PlantCase& p : plants_) CascadedPidController probe(PidGains::FromVector(lower_), p.nominal_model, controller_options_);
  if (std::any_of(goals_.begin(), goals_.end(), [](const TuningGoal& g) { return IsLoopGoal(g.type); }))
    MakeLoopAnalysers();
}

std::vector<int> PidTuningProblem::DistinctLoopCases() const {
  // Noise realisations of one case (copies of its simulator under other
  // seeds, the same controller model) have one linearised loop: the
  // analysis reads neither noise nor gusts.
  std::vector<int> distinct;
  for (int p = 0; p < num_plants(); ++p) {
    const PlantCase& mine = plants_[p];
    const bool realisation = std::any_of(distinct.begin(), distinct.end(), [&](int q) {
      return mine.simulator.CopiesOfOne(plants_[q].simulator) && mine.nominal_model == plants_[q].nominal_model;
    });
    if (!realisation) distinct.push_back(p);
  }
  return distinct;
}

void PidTuningProblem::MakeLoopAnalysers() {
  // Each distinct loop analysed once; the worst over plants is the same.
  analysed_plants_ = DistinctLoopCases();
  for (const int p : analysed_plants_) analysers_.push_back(MakeAnalyser(p));
}

ClosedLoopAnalyser PidTuningProblem::MakeAnalyser(int plant) const {
  const PlantCase& p = plants_.at(plant);
  return ClosedLoopAnalyser(p.simulator.plant(), p.simulator.plant_options(), p.nominal_model, controller_options_,
                            p.simulator.scenario());
}

void PidTuningProblem::ScoreLoopGoals(const Eigen::VectorXd& gains, GoalEvaluation* e) const {
  if (analysers_.empty() || e->diverged) return;
  ApplyLoopScores(LoopScores(gains), e);
}

PidTuningProblem::LoopScoreList PidTuningProblem::LoopScores(const Eigen::VectorXd& gains) const {
  const bool margins = std::any_of(goals_.begin(), goals_.end(), [](const TuningGoal& g) { return NeedsMargins(g); });
  std::vector<Eigen::VectorXd> scores;
  for (const ClosedLoopAnalyser& analyser : analysers_) {
    std::vector<PointAnalysis> points;
    try {
      points = analyser.Analyse(PidGains::FromVector(gains), margins ? MarginDetail::kDisk : MarginDetail::kNone);
    } catch (const std::exception&) {  // an eigenvalue iteration that failed: the goal is unmeasured
      return std::nullopt;
    }
    Eigen::VectorXd v = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(goals_.size()));
    for (size_t i = 0; i < goals_.size(); ++i)
      if (IsLoopGoal(goals_[i].type)) v[static_cast<Eigen::Index>(i)] = LoopGoalValue(goals_[i], points);
    scores.push_back(std::move(v));
  }
  return scores;
}

void PidTuningProblem::ApplyLoopScores(const LoopScoreList& scores, GoalEvaluation* e) const {
  if (analysers_.empty() || e->diverged) return;
  for (size_t i = 0; i < goals_.size(); ++i) {
    if (!IsLoopGoal(goals_[i].type)) continue;
    if (!scores) {
      e->goal_values[i] = kUnmeasuredGoalValue;
      continue;
    }
    for (const Eigen::VectorXd& v : *scores)  // the worst over plants, in their order
      e->goal_values[i] = std::max(e->goal_values[i], v[static_cast<Eigen::Index>(i)]);
  }
}

std::string PidTuningProblem::DescribeLoopGoalMiss(const Eigen::VectorXd& gains, int goal) const {
  for (size_t a = 0; a < analysers_.size(); ++a) {
    const std::string miss =
        DescribeLoopMiss(goals_.at(goal), analysers_[a].Analyse(PidGains::FromVector(gains), MarginDetail::kDisk));
    if (!miss.empty()) return num_plants() > 1 ? miss + " on " + plants_[analysed_plants_[a]].name : miss;
  }
  return "";
}

SimulationResult PidTuningProblem::Simulate(const Eigen::VectorXd& gains, int plant) const {
  return Simulate(gains, plant, true);
}

std::unique_ptr<CascadedPidController> PidTuningProblem::MakeController(const Eigen::VectorXd& gains,
                                                                       int plant) const {
  return std::make_unique<CascadedPidController>(PidGains::FromVector(gains), nominal_dynamics_.at(plant),
                                                 controller_options_);
}

SimulationResult PidTuningProblem::Simulate(const Eigen::VectorXd& gains, int plant, bool record_trajectory) const {
  return plants_.at(plant).simulator.Run(*MakeController(gains, plant), record_trajectory);
}

GoalEvaluation PidTuningProblem::Combine(std::vector<SimulationResult> runs) const {
  // Whole blocks of realisations are reduced by the statistic; anything else
  // (one run, as Objectives passes) by the worst case alone.
  const size_t block = static_cast<size_t>(options_.noise_realisations);
  const bool by_blocks = block > 1 && !runs.empty() && runs.size() % block == 0;
  GoalEvaluation e;
  e.goal_values = Eigen::VectorXd::Zero(goals_.size());
  for (size_t p = 0; p < runs.size(); ++p) {
    const SimulationResult& r = runs[p];
    // Diverged, or the integrator gave up on these gains (too stiff to fly at
    // the set accuracy): both infeasible by the fraction not completed; at
    // least a sample's worth, so a run that stopped at once still counts.
    if (r.status != SimulationStatus::kCompleted) {
      const double fraction = std::max(r.fraction_not_completed, 1e-9);
      if (!e.diverged || fraction > e.fraction_not_completed) e.worst_plant = static_cast<int>(p);
      e.diverged = true;
      e.fraction_not_completed = std::max(e.fraction_not_completed, fraction);
    }
    if (by_blocks) continue;  // reduced per block below
    for (size_t i = 0; i < goals_.size(); ++i)
      if (!IsLoopGoal(goals_[i].type))  // scored by ScoreLoopGoals on the gains
        e.goal_values[i] = std::max(e.goal_values[i], GoalValue(goals_[i], r.metrics, context_));
  }
  if (by_blocks) {
    std::vector<double> values(block);
    for (size_t first = 0; first + block <= runs.size(); first += block) {
      for (size_t i = 0; i < goals_.size(); ++i) {
        if (IsLoopGoal(goals_[i].type)) continue;  // scored by ScoreLoopGoals on the gains
        for (size_t r = 0; r < block; ++r) values[r] = GoalValue(goals_[i], runs[first + r].metrics, context_);
        e.goal_values[i] = std::max(e.goal_values[i], ApplyNoiseStatistic(options_.noise_statistic, values));
      }
    }
  }
  e.runs = std::move(runs);
  return e;
}

GoalEvaluation PidTuningProblem::EvaluateGoals(const Eigen::VectorXd& gains) const {
  std::vector<SimulationResult> runs;
  for (int p = 0; p < num_plants(); ++p) runs.push_back(Simulate(gains, p, true));
  GoalEvaluation e = Combine(std::move(runs));
  ScoreLoopGoals(gains, &e);
  return e;
}

void PidTuningProblem::Score(const GoalEvaluation& e, solvers::VectorRef f, solvers::VectorRef g) const {
  g.setZero();
  if (e.diverged) {
    f.setConstant(kDivergedObjective * (1.0 + e.fraction_not_completed));
    g[0] = kDivergedViolation * (1.0 + e.fraction_not_completed);
    return;
  }
  for (size_t i = 0; i < soft_.size(); ++i) f[i] = e.goal_values[soft_[i]];
  for (size_t j = 0; j < hard_.size(); ++j) g[1 + j] = std::min(e.goal_values[hard_[j]] - 1.0, kGoalViolationCap);
}

Eigen::VectorXd PidTuningProblem::Objectives(const SimulationResult& r) const {
  std::vector<SimulationResult> runs{r};
  const GoalEvaluation e = Combine(std::move(runs));
  Eigen::VectorXd f(NumObjectives()), g(NumInequalityConstraints());
  Score(e, f, g);
  return f;
}

bool PidTuningProblem::Evaluate(solvers::ConstVectorRef x, solvers::VectorRef f, solvers::VectorRef g) const {
  const GoalEvaluation e = EvaluateGoals(x);
  if (e.diverged) ++diverged_;
  Score(e, f, g);
  return f.allFinite() && g.allFinite();
}

bool PidTuningProblem::FliesInLanes(int plant) const {
  return lanes_ > 0 && LaneFlights::Supports(plants_[plant].simulator);
}

bool PidTuningProblem::AllFlyInLanes() const {
  for (int p = 0; p < num_plants(); ++p)
    if (!FliesInLanes(p)) return false;
  return true;
}

std::vector<SimulationResult> PidTuningProblem::SimulateBatch(const Eigen::MatrixXd& x, int num_threads,
                                                              bool keep_trajectories) const {
  const int count = static_cast<int>(x.cols());
  const int plants = num_plants();
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  std::vector<SimulationResult> runs(static_cast<size_t>(count) * plants);
  // The cases that fly in lanes share the lane pool; the others (actuator
  // lag, other integrators, or lanes() == 0) fly one at a time. Each flight's result is the same either way.
  std::vector<int> in_lanes, single;
  for (int p = 0; p < plants; ++p) (FliesInLanes(p) ? in_lanes : single).push_back(p);
  if (!in_lanes.empty()) SimulatePool(x, threads, keep_trajectories, in_lanes, &runs);
  if (!single.empty()) {
    // One (gain set, plant) flight per task.
    const int cases = static_cast<int>(single.size());
    std::vector<std::exception_ptr> errors(static_cast<size_t>(count) * cases);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
    for (int task = 0; task < count * cases; ++task) {
      if (StopRequested()) continue;  // the batch is thrown away below
      const int k = task / cases, p = single[task % cases];
      try {
        runs[static_cast<size_t>(k) * plants + p] = Simulate(x.col(k), p, keep_trajectories);
      } catch (...) {
        errors[task] = std::current_exception();
      }
    }
    for (const auto& error : errors)
      if (error) std::rethrow_exception(error);
  }
  if (StopRequested()) throw solvers::EvaluationStopped();
  return runs;
}

int PidTuningProblem::LanesPerThread(int flights, int threads) const {
  // Every thread should get a share of a small pool: 16 flights on two
  // threads fly in 8 lanes each, not 16 in one thread's lanes while the
  // other waits. Whole SIMD batches (a lane count below the batch width runs
  // scalar code), and never more than lanes().
  const int width = models::FixedLinkDynamics::LaneWidth();
  const int share = (flights + threads - 1) / std::max(1, threads);
  const bool grows = !lanes_chosen_ && lanes_ > 0 && share >= kFlightsPerLaneToGrow * (lanes_ + width);
  const int most = grows ? lanes_ + width : lanes_;
  return std::min(most, std::max(width, share - share % width));
}

void PidTuningProblem::FlySharesOnThreads(const std::vector<PoolShare>& shares, int threads, int lanes,
                                          bool keep_trajectories,
                                          const std::function<void(const std::atomic<int>&)>& then) {
  // One pool per share's case, drained share after share and case after
  // case by every thread's lanes: a lane that frees takes the next waiting
  // flight, whichever thread it belongs to, and a thread whose pool is empty
  // goes on to the next. Every flight's result is the same in any lane and
  // batch (bit-identical to one at a time), so the schedule changes timing only.
  std::vector<std::vector<std::unique_ptr<LaneFlights::Pool>>> pools(shares.size());
  for (size_t s = 0; s < shares.size(); ++s) {
    const PidTuningProblem* problem = shares[s].problem;
    shares[s].flown->assign(shares[s].cases.size(), std::vector<SimulationResult>(shares[s].x->cols()));
    for (size_t c = 0; c < shares[s].cases.size(); ++c)
      pools[s].push_back(std::make_unique<LaneFlights::Pool>(static_cast<int>(shares[s].x->cols()),
                                                             [problem] { return problem->StopRequested(); }));
  }
  std::atomic<int> flying(threads);
  std::vector<std::exception_ptr> errors(threads);
#pragma omp parallel num_threads(threads) if (threads != 1)
  {
    const int me = omp_get_thread_num();
    try {
      for (size_t s = 0; s < shares.size(); ++s) {
        const PoolShare& share = shares[s];
        for (size_t c = 0; c < share.cases.size(); ++c) {
          const int plant = share.cases[c];
          LaneFlights flier(share.problem->plants_[plant].simulator, lanes, keep_trajectories);
          auto make_controller = [&](int i) -> std::unique_ptr<Controller> {
            return share.problem->MakeController(share.x->col(i), plant);
          };
          flier.FlyPool(*pools[s][c], make_controller, &(*share.flown)[c], share.done, share.ends_early);
        }
      }
    } catch (...) {
      errors[me] = std::current_exception();
      for (auto& share_pools : pools)
        for (auto& p : share_pools) p->Close();  // the others stop taking flights
    }
    flying.fetch_sub(1);
    try {
      if (then) then(flying);
    } catch (...) {
      if (!errors[me]) errors[me] = std::current_exception();
    }
  }
  for (const auto& error : errors)
    if (error) std::rethrow_exception(error);
}

void PidTuningProblem::SimulatePool(const Eigen::MatrixXd& x, int threads, bool keep_trajectories,
                                    const std::vector<int>& cases, std::vector<SimulationResult>* runs) const {
  std::vector<std::vector<SimulationResult>> flown;
  FlySharesOnThreads({{this, &x, cases, &flown, nullptr}}, threads, LanesPerThread(static_cast<int>(x.cols()), threads),
                     keep_trajectories, nullptr);
  const size_t all = static_cast<size_t>(num_plants());
  for (size_t c = 0; c < cases.size(); ++c)
    for (size_t k = 0; k < flown[c].size(); ++k) (*runs)[k * all + cases[c]] = std::move(flown[c][k]);
}

namespace {

// The loop goals of a batch's gain sets, formed by whichever thread gets to
// them first: a thread whose share of the flights is done forms those of
// gain sets still flying (FormOne), so that they are ready when the
// flights end; a gain set whose flights end first has its scores formed
// when it is scored (Get). Each is formed once, by LoopScores, so the
// values are the same whoever forms them, and when.
class LoopScoresAhead {
 public:
  LoopScoresAhead(const PidTuningProblem& problem, const Eigen::MatrixXd& x)
      : problem_(problem), x_(x), state_(static_cast<size_t>(x.cols())), scores_(static_cast<size_t>(x.cols())) {
    for (auto& s : state_) s.store(kNone);
  }
  // Forms the scores of the first gain set not yet claimed whose flights
  // are not all done; false when there is none (or no loop goal).
  bool FormOne(const std::vector<std::atomic<int>>& flights_done, int plants) {
    if (!problem_.HasLoopGoals()) return false;
    for (size_t k = 0; k < state_.size(); ++k) {
      if (flights_done[k].load() >= plants) continue;  // scored with its flights
      int expected = kNone;
      if (!state_[k].compare_exchange_strong(expected, kForming)) continue;
      Form(k);
      return true;
    }
    return false;
  }
  // Gain set k's scores: formed here unless another thread has (or is forming them).
  const PidTuningProblem::LoopScoreList& Get(int k) {
    int expected = kNone;
    if (state_[k].compare_exchange_strong(expected, kForming)) Form(k);
    while (state_[k].load() != kFormed) {
      if (state_[k].load() == kNone) return Get(k);  // the other thread failed: form them here
      std::this_thread::yield();
    }
    return scores_[k];
  }

 private:
  static constexpr int kNone = 0, kForming = 1, kFormed = 2;
  void Form(size_t k) {
    try {
      scores_[k] = problem_.LoopScores(x_.col(static_cast<Eigen::Index>(k)));
    } catch (...) {
      state_[k].store(kNone);
      throw;
    }
    state_[k].store(kFormed);
  }
  const PidTuningProblem& problem_;
  const Eigen::MatrixXd& x_;
  std::vector<std::atomic<int>> state_;
  std::vector<PidTuningProblem::LoopScoreList> scores_;
};

// One problem's gain sets in a pool: their flights' results per plant, and
// each gain set, once its flights are all done, combined and its loop goals
// scored, by whichever thread claims it first.
class PoolScores {
 public:
  PoolScores(const PidTuningProblem& problem, const Eigen::MatrixXd& x)
      : problem_(problem), flights_done_(static_cast<size_t>(x.cols())), scored_(static_cast<size_t>(x.cols())),
        evaluations_(static_cast<size_t>(x.cols())), ahead_(problem, x) {
    for (size_t k = 0; k < scored_.size(); ++k) flights_done_[k].store(0), scored_[k].store(false);
  }
  std::vector<std::vector<SimulationResult>>* flown() { return &flown_; }
  void FlightDone(int k) { flights_done_[k].fetch_add(1); }
  // Scores every gain set whose flights are done and no thread has claimed;
  // whether some gain set still waits for its flights.
  bool ScoreWhatIsDone() {
    bool waiting = false;
    for (size_t k = 0; k < scored_.size(); ++k) {
      if (scored_[k].load()) continue;
      if (flights_done_[k].load() < problem_.num_plants()) {
        waiting = true;
      } else if (!scored_[k].exchange(true)) {
        Score(static_cast<int>(k));
      }
    }
    return waiting;
  }
  // The loop goals of one gain set still flying (they need the gains alone);
  // false when there is none left to form.
  bool FormOneAhead() { return ahead_.FormOne(flights_done_, problem_.num_plants()); }
  std::vector<GoalEvaluation> Take() { return std::move(evaluations_); }

 private:
  void Score(int k) {
    std::vector<SimulationResult> mine;
    for (auto& plant : flown_) mine.push_back(std::move(plant[k]));
    evaluations_[k] = problem_.Combine(std::move(mine));
    if (problem_.HasLoopGoals() && !evaluations_[k].diverged) problem_.ApplyLoopScores(ahead_.Get(k), &evaluations_[k]);
  }
  const PidTuningProblem& problem_;
  std::vector<std::vector<SimulationResult>> flown_;
  std::vector<std::atomic<int>> flights_done_;
  std::vector<std::atomic<bool>> scored_;
  std::vector<GoalEvaluation> evaluations_;
  LoopScoresAhead ahead_;
};

}  // namespace

std::vector<std::vector<GoalEvaluation>> PidTuningProblem::EvaluateGoalsInOnePool(
    const std::vector<const PidTuningProblem*>& problems, const Eigen::MatrixXd& x, int threads,
    bool keep_trajectories, bool verdicts_only) {
  std::vector<std::unique_ptr<PoolScores>> scores;
  std::vector<PoolShare> shares;
  for (const PidTuningProblem* problem : problems) {
    scores.push_back(std::make_unique<PoolScores>(*problem, x));
    std::vector<int> cases(problem->num_plants());
    for (int p = 0; p < problem->num_plants(); ++p) cases[p] = p;
    PoolScores* mine = scores.back().get();
    shares.push_back({problem, &x, cases, mine->flown(), [mine](int k) { mine->FlightDone(k); },
                      verdicts_only ? problem->EndsAtCertainMiss() : nullptr});
  }
  // After its shares: score what is done; while flights are still in other
  // threads' lanes, form the loop goals of the gain sets still flying, then
  // wait, until no thread flies (a stopped or failed pool leaves some never done).
  auto score_what_is_done = [&](const std::atomic<int>& flying) {
    std::chrono::nanoseconds waited(0);
    for (int idle = 0;; ++idle) {
      const bool pool_over = flying.load() == 0;  // before the scan: then every done flight is seen
      bool waiting = false;
      for (auto& s : scores) waiting = s->ScoreWhatIsDone() || waiting;
      if (!waiting || pool_over) {
        problems.front()->pool_waiting_ns_.fetch_add(waited.count(), std::memory_order_relaxed);
        return;
      }
      bool formed = false;
      for (size_t i = 0; i < scores.size() && !formed; ++i)
        if (scores[i]->FormOneAhead()) formed = true, problems[i]->loop_scores_ahead_.fetch_add(1);
      if (formed) {
        idle = 0;
        continue;
      }
      // A flight takes milliseconds: after a few rounds, nap instead of
      // spinning, so that a shared core (gnuplot, another job) gets the time.
      const auto start = std::chrono::steady_clock::now();
      if (idle < 64) {
        std::this_thread::yield();
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
      waited += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - start);
    }
  };
  const int lanes = problems.front()->LanesPerThread(static_cast<int>(x.cols()), threads);
  FlySharesOnThreads(shares, threads, lanes, keep_trajectories, score_what_is_done);
  std::vector<std::vector<GoalEvaluation>> evaluations;
  for (size_t i = 0; i < problems.size(); ++i) {
    if (problems[i]->StopRequested()) throw solvers::EvaluationStopped();
    evaluations.push_back(scores[i]->Take());
  }
  return evaluations;
}

std::vector<std::vector<GoalEvaluation>> PidTuningProblem::EvaluateGoalsOfEach(
    const std::vector<const PidTuningProblem*>& problems, const Eigen::MatrixXd& x, int num_threads) {
  const bool all_in_lanes =
      std::all_of(problems.begin(), problems.end(), [](const PidTuningProblem* p) { return p->AllFlyInLanes(); });
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  if (all_in_lanes && !problems.empty()) return EvaluateGoalsInOnePool(problems, x, threads, false);
  std::vector<std::vector<GoalEvaluation>> evaluations;
  for (const PidTuningProblem* problem : problems) evaluations.push_back(problem->EvaluateGoalsBatch(x, threads, false));
  return evaluations;
}

std::vector<GoalEvaluation> PidTuningProblem::EvaluateGoalsBatch(const Eigen::MatrixXd& x, int num_threads,
                                                                 bool keep_trajectories) const {
  const int count = static_cast<int>(x.cols());
  const int plants = num_plants();
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  if (AllFlyInLanes()) return std::move(EvaluateGoalsInOnePool({this}, x, threads, keep_trajectories).front());
  std::vector<SimulationResult> runs = SimulateBatch(x, num_threads, keep_trajectories);
  std::vector<GoalEvaluation> evaluations;
  for (int k = 0; k < count; ++k) {
    std::vector<SimulationResult> mine(std::make_move_iterator(runs.begin() + k * plants),
                                       std::make_move_iterator(runs.begin() + (k + 1) * plants));
    evaluations.push_back(Combine(std::move(mine)));
  }
  if (!analysers_.empty()) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads != 1)
    for (int k = 0; k < count; ++k) ScoreLoopGoals(x.col(k), &evaluations[k]);
  }
  return evaluations;
}

LaneFlights::EndsEarly PidTuningProblem::EndsAtCertainMiss() const {
  const bool worst_of_realisations =
      options_.noise_realisations == 1 || options_.noise_statistic == NoiseStatistic::kMax;
  if (!worst_of_realisations || hard_.empty()) return nullptr;
  return [this](const ClosedLoopStepper& flight) {
    const Metrics m = flight.MetricsSoFar();
    return std::any_of(hard_.begin(), hard_.end(), [&](int j) {
      return MissedForCertain(goals_[j], m, flight.num_samples(), context_);
    });
  };
}

bool PidTuningProblem::MeetsHardGoals(const GoalEvaluation& e) const {
  if (e.diverged) return false;
  return std::all_of(hard_.begin(), hard_.end(), [&](int j) { return e.goal_values[j] <= 1.0; });
}

PidTuningProblem::HardGoalVerdicts PidTuningProblem::MeetHardGoalsBatch(const Eigen::MatrixXd& x,
                                                                        int num_threads) const {
  const int threads = num_threads > 0 ? num_threads : omp_get_max_threads();
  const std::vector<GoalEvaluation> evaluations =
      AllFlyInLanes() ? std::move(EvaluateGoalsInOnePool({this}, x, threads, false, true).front())
                   : EvaluateGoalsBatch(x, threads, false);
  HardGoalVerdicts v;
  for (const GoalEvaluation& e : evaluations) {
    v.meets.push_back(MeetsHardGoals(e));
    for (const SimulationResult& r : e.runs) v.flights_ended_early += r.status == SimulationStatus::kStopped ? 1 : 0;
  }
  return v;
}

void PidTuningProblem::EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f,
                                     Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok) const {
  std::vector<GoalEvaluation> evaluations;
  EvaluateBatch(x, num_threads, f, g, ok, &evaluations);
}

void PidTuningProblem::EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f,
                                     Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok,
                                     std::vector<GoalEvaluation>* evaluations) const {
  const int count = static_cast<int>(x.cols());
  f->resize(NumObjectives(), count);
  g->resize(NumInequalityConstraints(), count);
  ok->assign(count, 0);
  *evaluations = EvaluateGoalsBatch(x, num_threads, false);
  for (int k = 0; k < count; ++k) {
    if ((*evaluations)[k].diverged) ++diverged_;
    auto fk = f->col(k);
    auto gk = g->col(k);
    Score((*evaluations)[k], fk, gk);
    (*ok)[k] = fk.allFinite() && gk.allFinite() ? 1 : 0;
  }
}

}  // namespace sera::tuning
