#include "sera/solvers/nsga2.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/indicators.h"

namespace sera::solvers {
namespace {

// Deb et al. 2002's settings for the benchmark problems.
Nsga2Options BenchmarkOptions(const BenchmarkProblem& problem, int population, int generations,
                              std::uint64_t seed, int threads = 1) {
  Nsga2Options options;
  options.population_size = population;
  options.generations = generations;
  options.crossover_probability = 0.9;
  options.mutation_probability = 1.0 / problem.NumVariables();
  options.seed = seed;
  options.num_threads = threads;
  options.hypervolume_reference = problem.ReferencePoint();
  return options;
}

Eigen::MatrixXd FrontObjectives(const Summary& summary) {
  Eigen::MatrixXd f(summary.solutions.front().f.size(), static_cast<Eigen::Index>(summary.solutions.size()));
  for (std::size_t k = 0; k < summary.solutions.size(); ++k) f.col(k) = summary.solutions[k].f;
  return f;
}

double MedianHypervolumeRatio(const BenchmarkProblem& problem, int population, int generations) {
  const double best = problem.TrueFrontHypervolume(problem.ReferencePoint());
  std::vector<double> ratios;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Summary summary = Nsga2(BenchmarkOptions(problem, population, generations, seed)).Solve(problem);
    EXPECT_EQ(summary.termination, TerminationType::kMaxIterations) << summary.message;
    ratios.push_back(Hypervolume(FrontObjectives(summary), problem.ReferencePoint()) / best);
  }
  std::sort(ratios.begin(), ratios.end());
  for (double r : ratios) std::cout << "  hypervolume ratio " << r << "\n";
  return ratios[2];
}

void ExpectSameRun(const Summary& a, const Summary& b) {
  ASSERT_EQ(a.solutions.size(), b.solutions.size());
  for (std::size_t k = 0; k < a.solutions.size(); ++k) {
    // Bit-identical, not merely close.
    ASSERT_EQ(a.solutions[k].x, b.solutions[k].x) << k;
    ASSERT_EQ(a.solutions[k].f, b.solutions[k].f) << k;
  }
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k) {
    ASSERT_EQ(a.history[k].evaluations, b.history[k].evaluations);
    ASSERT_EQ(a.history[k].failed_evaluations, b.history[k].failed_evaluations);
    ASSERT_EQ(a.history[k].front_size, b.history[k].front_size);
    if (!std::isnan(a.history[k].hypervolume)) {
      ASSERT_EQ(a.history[k].hypervolume, b.history[k].hypervolume);
    }
  }
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.violating_evaluations, b.violating_evaluations);
  EXPECT_EQ(a.iterations, b.iterations);
}

// Feasible only outside the unit circle: the front is the quarter circle
// x0^2 + x1^2 = 1 with f = x, and most of the box is infeasible. Points with
// x0 > 0.95 fail to evaluate (false), points with x1 > 0.97 give a NaN, and
// the cost of an evaluation varies with x so that threads finish out of order.
class CircleProblem final : public Problem {
 public:
  std::string Name() const override { return "circle"; }
  int NumObjectives() const override { return 2; }
  int NumInequalityConstraints() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d::Zero(); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::Vector2d::Ones(); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    volatile double spin = 0.0;
    for (int i = 0; i < static_cast<int>(2000 * x[0]); ++i) spin = spin + std::sin(i);
    if (x[0] > 0.95) return false;
    f[0] = x[0];
    f[1] = x[1] > 0.97 ? std::nan("") : x[1];
    g[0] = 1.0 - x.squaredNorm();
    return true;
  }
};

TEST(Nsga2Options, DefaultsAreTable52AndValid) {
  const Nsga2Options options;
  EXPECT_EQ(options.population_size, 60);
  EXPECT_EQ(options.generations, 50);
  EXPECT_EQ(options.crossover_probability, 0.9);
  EXPECT_EQ(options.mutation_probability, 0.33);
  EXPECT_EQ(options.crossover_eta, 20.0);
  EXPECT_EQ(options.mutation_eta, 20.0);
  std::string why;
  EXPECT_TRUE(options.IsValid(&why)) << why;
}

TEST(Nsga2Options, IsValidNamesTheBadFieldAndItsRange) {
  struct Case {
    const char* field;
    void (*spoil)(Nsga2Options*);
  };
  const Case cases[] = {
      {"population_size", [](Nsga2Options* o) { o->population_size = 3; }},
      {"generations", [](Nsga2Options* o) { o->generations = -1; }},
      {"crossover_probability", [](Nsga2Options* o) { o->crossover_probability = 1.5; }},
      {"mutation_probability", [](Nsga2Options* o) { o->mutation_probability = std::nan(""); }},
      {"crossover_eta", [](Nsga2Options* o) { o->crossover_eta = -1.0; }},
      {"mutation_eta", [](Nsga2Options* o) { o->mutation_eta = 1e9; }},
      {"num_threads", [](Nsga2Options* o) { o->num_threads = -2; }},
      {"hypervolume_reference", [](Nsga2Options* o) { o->hypervolume_reference = Eigen::Vector2d(1, std::nan("")); }},
      {"observers", [](Nsga2Options* o) { o->observers.push_back(nullptr); }},
  };
  for (const Case& c : cases) {
    Nsga2Options options;
    c.spoil(&options);
    std::string why;
    EXPECT_FALSE(options.IsValid(&why)) << c.field;
    EXPECT_NE(why.find(c.field), std::string::npos) << why;
    // A solver with such options reports it and does not run.
    const Summary summary = Nsga2(options).Solve(Zdt(1));
    EXPECT_EQ(summary.termination, TerminationType::kInvalidInput);
    EXPECT_EQ(summary.evaluations, 0);
  }
  Nsga2Options wrong_reference;
  wrong_reference.hypervolume_reference = Eigen::Vector3d(1, 1, 1);
  const Summary summary = Nsga2(wrong_reference).Solve(Zdt(1));
  EXPECT_EQ(summary.termination, TerminationType::kInvalidInput);
  EXPECT_NE(summary.message.find("hypervolume_reference"), std::string::npos);
}

TEST(Nsga2, ReachesNinetyNinePercentOfTheZdt1FrontHypervolume) {
  // Population 100, 250 generations, median of 5 seeds, reference (1.1, 1.1).
  const Zdt zdt1(1);
  EXPECT_GE(MedianHypervolumeRatio(zdt1, 100, 250), 0.99);
}

TEST(Nsga2, ReachesEightySixPercentOfTheDtlz2FrontHypervolume) {
  // Same budget, reference (1.1, 1.1, 1.1).
  const Dtlz dtlz2(2, 3);
  EXPECT_GE(MedianHypervolumeRatio(dtlz2, 100, 250), 0.86);
}

TEST(Nsga2, ResultsAreBitIdenticalForOneTwoAndThreeThreads) {
  const Zdt zdt1(1);
  const Summary one = Nsga2(BenchmarkOptions(zdt1, 40, 30, 7, 1)).Solve(zdt1);
  const Summary two = Nsga2(BenchmarkOptions(zdt1, 40, 30, 7, 2)).Solve(zdt1);
  ExpectSameRun(one, two);
  const CircleProblem circle;
  Nsga2Options options;
  options.population_size = 30;
  options.generations = 25;
  options.seed = 3;
  options.hypervolume_reference = Eigen::Vector2d(1.1, 1.1);
  std::vector<Summary> runs;
  for (int threads : {1, 2, 3}) {
    options.num_threads = threads;
    runs.push_back(Nsga2(options).Solve(circle));
    ASSERT_EQ(runs.back().termination, TerminationType::kMaxIterations) << runs.back().message;
  }
  EXPECT_GT(runs[0].failed_evaluations, 0);
  ExpectSameRun(runs[0], runs[1]);
  ExpectSameRun(runs[0], runs[2]);
}

TEST(Nsga2, SameSeedRepeatsOtherSeedDiffers) {
  const Zdt zdt2(2);
  const Summary a = Nsga2(BenchmarkOptions(zdt2, 20, 10, 5)).Solve(zdt2);
  const Summary b = Nsga2(BenchmarkOptions(zdt2, 20, 10, 5)).Solve(zdt2);
  const Summary c = Nsga2(BenchmarkOptions(zdt2, 20, 10, 6)).Solve(zdt2);
  ExpectSameRun(a, b);
  EXPECT_NE(a.solutions.front().x, c.solutions.front().x);
}

// Records every decision vector the population held at generation 0.
class InitialPopulation final : public Nsga2Observer {
 public:
  ObserverAction OnGeneration(const Nsga2State& state) override {
    if (state.generation == 0) x = state.x;
    return ObserverAction::kContinue;
  }
  Eigen::MatrixXd x;
};

TEST(Nsga2, CrossoverAndMutationProbabilitiesTakeEffect) {
  const Zdt zdt1(1);
  auto count_new = [&](double crossover, double mutation) {
    InitialPopulation initial;
    Nsga2Options options = BenchmarkOptions(zdt1, 20, 10, 4);
    options.crossover_probability = crossover;
    options.mutation_probability = mutation;
    options.observers = {&initial};
    const Summary s = Nsga2(options).Solve(zdt1);
    int fresh = 0;
    for (const Solution& solution : s.solutions) {
      bool seen = false;
      for (Eigen::Index c = 0; c < initial.x.cols() && !seen; ++c) seen = initial.x.col(c) == solution.x;
      fresh += seen ? 0 : 1;
    }
    return fresh;
  };
  // Without variation, selection only reshuffles the initial individuals.
  EXPECT_EQ(count_new(0.0, 0.0), 0);
  EXPECT_GT(count_new(1.0, 0.0), 0);
  EXPECT_GT(count_new(0.0, 0.5), 0);
}

TEST(Nsga2, HistoryCountsEvaluationsPerGeneration) {
  const Zdt zdt1(1);
  const Summary s = Nsga2(BenchmarkOptions(zdt1, 24, 12, 1)).Solve(zdt1);
  ASSERT_EQ(s.history.size(), 13u);
  for (int t = 0; t <= 12; ++t) {
    EXPECT_EQ(s.history[t].iteration, t);
    EXPECT_EQ(s.history[t].evaluations, 24 * (t + 1));
    EXPECT_GE(s.history[t].hypervolume, 0.0);
  }
  EXPECT_EQ(s.evaluations, 24 * 13);
  EXPECT_EQ(s.iterations, 12);
  EXPECT_NEAR(s.history.back().hypervolume, Hypervolume(FrontObjectives(s), zdt1.ReferencePoint()), 1e-15);
  EXPECT_NE(s.BriefReport().find("nsga2 on zdt1: max_iterations"), std::string::npos) << s.BriefReport();
}

// Sleeps in every observer call and in every batch of evaluations, so that
// where the wall time went is known from the outside.
class SleepingObserver final : public Nsga2Observer {
 public:
  ObserverAction OnGeneration(const Nsga2State&) override {
    std::this_thread::sleep_for(std::chrono::milliseconds(4));
    ++calls;
    return ObserverAction::kContinue;
  }
  int calls = 0;
};

class SleepingZdt1 final : public Problem {
 public:
  std::string Name() const override { return "sleeping zdt1"; }
  int NumObjectives() const override { return 2; }
  int NumInequalityConstraints() const override { return 0; }
  Eigen::VectorXd LowerBounds() const override { return zdt1_.LowerBounds(); }
  Eigen::VectorXd UpperBounds() const override { return zdt1_.UpperBounds(); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override { return zdt1_.Evaluate(x, f, g); }
  void EvaluateBatch(const Eigen::MatrixXd& x, int threads, Eigen::MatrixXd* f, Eigen::MatrixXd* g,
                     std::vector<std::uint8_t>* ok) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(6));
    ++batches;
    Problem::EvaluateBatch(x, threads, f, g, ok);
  }
  mutable int batches = 0;

 private:
  Zdt zdt1_{1};
};

TEST(Nsga2, SummaryTellsEvaluationAndObserverTimeApart) {
  SleepingZdt1 problem;
  SleepingObserver observer;
  Nsga2Options options = BenchmarkOptions(Zdt(1), 12, 5, 1);
  options.observers = {&observer};
  const Summary s = Nsga2(options).Solve(problem);
  ASSERT_EQ(s.termination, TerminationType::kMaxIterations) << s.message;
  EXPECT_EQ(problem.batches, 6);
  EXPECT_EQ(observer.calls, 6);
  // At least the time slept in each; together never more than the run.
  EXPECT_GE(s.evaluation_wall_time_s, 6 * 0.006);
  EXPECT_GE(s.observer_wall_time_s, 6 * 0.004);
  EXPECT_LE(s.evaluation_wall_time_s + s.observer_wall_time_s, s.wall_time_s);
}

// Captures the serialised state at one generation and stops there.
class StopAt final : public Nsga2Observer {
 public:
  explicit StopAt(int generation) : generation_(generation) {}
  ObserverAction OnGeneration(const Nsga2State& state) override {
    ++calls;
    if (state.generation != generation_) return ObserverAction::kContinue;
    bytes = state.Serialize();
    return ObserverAction::kStop;
  }
  std::string bytes;
  int calls = 0;

 private:
  int generation_;
};

TEST(Nsga2, ResumingAnInProcessCheckpointEqualsTheUninterruptedRun) {
  const CircleProblem circle;
  Nsga2Options options;
  options.population_size = 20;
  options.generations = 30;
  options.seed = 11;
  options.mutation_probability = 0.5;
  options.hypervolume_reference = Eigen::Vector2d(1.1, 1.1);
  const Summary uninterrupted = Nsga2(options).Solve(circle);
  for (int stop : {0, 1, 17, 29}) {
    StopAt observer(stop);
    Nsga2Options first = options;
    first.observers = {&observer};
    const Summary partial = Nsga2(first).Solve(circle);
    ASSERT_EQ(partial.termination, TerminationType::kUserRequested) << partial.message;
    EXPECT_EQ(partial.iterations, stop);
    const Nsga2State state = Nsga2State::Deserialize(observer.bytes);
    Nsga2Options second = options;
    second.resume_from = &state;
    const Summary resumed = Nsga2(second).Solve(circle);
    ASSERT_EQ(resumed.termination, TerminationType::kMaxIterations) << resumed.message;
    ExpectSameRun(uninterrupted, resumed);
  }
}

TEST(Nsga2, ResumeMayRaiseTheGenerationLimitButNotChangeTheTrajectory) {
  const Zdt zdt1(1);
  StopAt keep(10);
  Nsga2Options short_run = BenchmarkOptions(zdt1, 20, 10, 2);
  short_run.observers = {&keep};
  const Summary s = Nsga2(short_run).Solve(zdt1);
  EXPECT_EQ(s.termination, TerminationType::kMaxIterations);  // stop at the last generation is completion
  const Nsga2State state = Nsga2State::Deserialize(keep.bytes);
  Nsga2Options longer = BenchmarkOptions(zdt1, 20, 25, 2);
  longer.resume_from = &state;
  ExpectSameRun(Nsga2(BenchmarkOptions(zdt1, 20, 25, 2)).Solve(zdt1), Nsga2(longer).Solve(zdt1));
  Nsga2Options other_seed = BenchmarkOptions(zdt1, 20, 25, 3);
  other_seed.resume_from = &state;
  const Summary refused = Nsga2(other_seed).Solve(zdt1);
  EXPECT_EQ(refused.termination, TerminationType::kInvalidInput);
  EXPECT_NE(refused.message.find("seed"), std::string::npos) << refused.message;
  Nsga2Options fewer = BenchmarkOptions(zdt1, 20, 5, 2);
  fewer.resume_from = &state;
  EXPECT_EQ(Nsga2(fewer).Solve(zdt1).termination, TerminationType::kInvalidInput);
  const Zdt zdt2(2);
  Nsga2Options other_problem = BenchmarkOptions(zdt2, 20, 25, 2);
  other_problem.resume_from = &state;
  EXPECT_NE(Nsga2(other_problem).Solve(zdt2).message.find("problem"), std::string::npos);
}

TEST(Nsga2State, SerialisationRoundTripsAndRejectsDamage) {
  const CircleProblem circle;
  StopAt observer(4);
  Nsga2Options options;
  options.population_size = 12;
  options.generations = 4;
  options.observers = {&observer};
  Nsga2(options).Solve(circle);
  const std::string bytes = observer.bytes;
  const Nsga2State state = Nsga2State::Deserialize(bytes);
  EXPECT_EQ(state.Serialize(), bytes);
  EXPECT_EQ(state.generation, 4);
  EXPECT_EQ(state.evaluations, 12 * 5);
  EXPECT_EQ(state.problem_name, "circle");
  EXPECT_EQ(state.history.size(), 5u);
  EXPECT_EQ(state.rank.size(), 12u);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x01;
  EXPECT_THROW(Nsga2State::Deserialize(flipped), std::runtime_error);
  EXPECT_THROW(Nsga2State::Deserialize(bytes.substr(0, bytes.size() - 9)), std::runtime_error);
  EXPECT_THROW(Nsga2State::Deserialize("not a checkpoint at all, just text"), std::runtime_error);
  EXPECT_THROW(Nsga2State::Deserialize(""), std::runtime_error);
}

TEST(Nsga2, CountsEvaluationsViolatingEachConstraint) {
  // Five given points, no generation: inside the unit circle (g > 0) are
  // (0.1, 0.1), (0.5, 0.5) and (0.2, 0.9); (0.9, 0.9) is outside; (0.96, 0.1)
  // fails to evaluate and counts for no constraint.
  const CircleProblem circle;
  Nsga2Options options;
  options.population_size = 5;
  options.generations = 0;
  options.initial_population.resize(2, 5);
  options.initial_population << 0.1, 0.5, 0.2, 0.9, 0.96,  //
      0.1, 0.5, 0.9, 0.9, 0.1;
  const Summary s = Nsga2(options).Solve(circle);
  EXPECT_EQ(s.failed_evaluations, 1);
  EXPECT_EQ(s.violating_evaluations, (std::vector<std::int64_t>{3}));
}

TEST(Nsga2, ConstrainedProblemEndsOnTheFeasibleFrontWithFailuresCounted) {
  const CircleProblem circle;
  Nsga2Options options;
  options.population_size = 40;
  options.generations = 150;
  options.mutation_probability = 0.5;
  const Summary s = Nsga2(options).Solve(circle);
  ASSERT_TRUE(s.IsSolutionUsable()) << s.message;
  EXPECT_GT(s.failed_evaluations, 0);
  EXPECT_LT(s.history.front().feasible_count, options.population_size);
  for (const Solution& solution : s.solutions) {
    EXPECT_TRUE(solution.feasible());
    EXPECT_TRUE(solution.f.allFinite());
    EXPECT_NEAR(solution.x.norm(), 1.0, 0.02);
  }
}

TEST(Nsga2, StopFlagEndsTheRunAfterTheCurrentGeneration) {
  std::atomic<bool> stop{false};
  class RaiseAt final : public Nsga2Observer {
   public:
    explicit RaiseAt(std::atomic<bool>* flag) : flag_(flag) {}
    ObserverAction OnGeneration(const Nsga2State& state) override {
      if (state.generation == 3) flag_->store(true);
      return ObserverAction::kContinue;
    }
    std::atomic<bool>* flag_;
  } raise(&stop);
  const Zdt zdt1(1);
  Nsga2Options options = BenchmarkOptions(zdt1, 20, 50, 1);
  options.observers = {&raise};
  options.stop_requested = &stop;
  const Summary s = Nsga2(options).Solve(zdt1);
  EXPECT_EQ(s.termination, TerminationType::kUserRequested);
  EXPECT_EQ(s.iterations, 3);
  EXPECT_TRUE(s.IsSolutionUsable());
}

class ThrowingBiObjectiveProblem final : public Problem {
 public:
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Zero(3); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Ones(3); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
    if (x[0] > 0.5) throw std::runtime_error("model blew up");
    f.setZero();
    return true;
  }
};

TEST(Nsga2, AnExceptionInEvaluateBecomesAFailureSummary) {
  Nsga2Options options;
  options.num_threads = 2;
  const Summary s = Nsga2(options).Solve(ThrowingBiObjectiveProblem());
  EXPECT_EQ(s.termination, TerminationType::kFailure);
  EXPECT_NE(s.message.find("model blew up"), std::string::npos);
  EXPECT_FALSE(s.IsSolutionUsable());
}

class Sphere final : public Problem {
 public:
  int NumObjectives() const override { return 1; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(3, -5.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(3, 5.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
    f[0] = x.squaredNorm();
    return true;
  }
};

TEST(Nsga2, MinimisesASingleObjective) {
  Nsga2Options options;
  options.generations = 100;
  const Summary s = Nsga2(options).Solve(Sphere());
  ASSERT_EQ(s.solutions.size(), 1u);
  EXPECT_LT(s.solutions[0].f[0], 1e-3);
  EXPECT_EQ(s.history.back().best_objective, s.solutions[0].f[0]);
}

TEST(Nsga2, RejectsProblemsWithInfiniteOrCrossedBounds) {
  class Crossed final : public Problem {
   public:
    int NumObjectives() const override { return 2; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d(0, 2); }
    Eigen::VectorXd UpperBounds() const override { return Eigen::Vector2d(1, 1); }
    bool Evaluate(ConstVectorRef, VectorRef, VectorRef) const override { return true; }
  };
  const Summary crossed = Nsga2(Nsga2Options()).Solve(Crossed());
  EXPECT_EQ(crossed.termination, TerminationType::kInvalidInput);
  EXPECT_NE(crossed.message.find("variable 1"), std::string::npos) << crossed.message;
  class Unbounded final : public Problem {
   public:
    int NumObjectives() const override { return 2; }
    Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d(0, 0); }
    Eigen::VectorXd UpperBounds() const override {
      return Eigen::Vector2d(1, std::numeric_limits<double>::infinity());
    }
    bool Evaluate(ConstVectorRef, VectorRef, VectorRef) const override { return true; }
  };
  const Summary unbounded = Nsga2(Nsga2Options()).Solve(Unbounded());
  EXPECT_EQ(unbounded.termination, TerminationType::kInvalidInput);
  EXPECT_NE(unbounded.message.find("finite bounds"), std::string::npos);
}

TEST(Summary, StartsAsNotRun) {
  const Summary summary;
  EXPECT_EQ(summary.termination, TerminationType::kNotRun);
  EXPECT_EQ(summary.message, "Solve was not called.");
  EXPECT_EQ(summary.BriefReport(), "Solve was not called.");
  EXPECT_FALSE(summary.IsSolutionUsable());
}

}  // namespace
}  // namespace sera::solvers
