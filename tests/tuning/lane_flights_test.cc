// Flights in SIMD lanes (LaneFlights) are bit-identical to flying each alone
// (ClosedLoopSimulator::Run): manual and seed sets, random sets from the
// Table 5.2 box of which many diverge, with and without payload, 1 and 3
// links, rotor limits, recorded trajectories and a lane count that is not a
// multiple of any SIMD batch; a diverging flight leaves its neighbours
// untouched; an integrator that gives up in a lane is the integrator's
// failure with the one-at-a-time message; the tuning problem's batch gives
// the same objectives with lanes and without.
#include "sera/tuning/lane_flights.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/pid_gains.h"
#include "tests/tuning/expect_same_results.h"
#include "tests/tuning/seed_tuning_problem.h"

namespace sera::tuning {
namespace {

using models::AerialManipulatorParameters;
using test_fixtures::ExpectSameResult;
using test_fixtures::SeedGoalsWithPoles;

struct Case {
  AerialManipulatorParameters params;
  ClosedLoopSimulator simulator;
};

Case MakeCase(int links, double payload_kg, double duration_s, PlantOptions plant = {}, SimulationOptions o = {}) {
  AerialManipulatorParameters params = AerialManipulatorParameters::Seed();
  params.links.resize(links);
  params.payload_kg = payload_kg;
  Scenario s = Scenario::Seed(links);
  s.duration_s = duration_s;
  return {params, ClosedLoopSimulator(params, plant, s, o)};
}

// Sets 4, 5, 6 and random sets uniform in [0, 50] per gain (most diverge).
std::vector<Eigen::VectorXd> GainPanel(int links, int random_sets) {
  std::vector<Eigen::VectorXd> panel;
  for (const char* name : {"set4", "set5", "set6"}) panel.push_back(PidGains::Named(name, links).ToVector());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> gain(0.0, 50.0);
  for (int i = 0; i < random_sets; ++i) {
    Eigen::VectorXd g(3 * (6 + links));
    for (auto& v : g) v = gain(rng);
    panel.push_back(g);
  }
  return panel;
}

// The panel as the columns of a batch, as the tuner hands a generation over.
Eigen::MatrixXd PanelColumns(const std::vector<Eigen::VectorXd>& panel) {
  Eigen::MatrixXd x(panel.front().size(), static_cast<Eigen::Index>(panel.size()));
  for (size_t i = 0; i < panel.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = panel[i];
  return x;
}

void ExpectLanesEqualAlone(const Case& c, const std::vector<Eigen::VectorXd>& panel, int lanes, bool record) {
  LaneFlights flier(c.simulator, lanes, record);
  const std::vector<SimulationResult> flown = flier.Fly(static_cast<int>(panel.size()), [&](int i) {
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params, CascadedPidOptions{});
  });
  ASSERT_EQ(flown.size(), panel.size());
  int diverged = 0;
  for (size_t i = 0; i < panel.size(); ++i) {
    CascadedPidController alone(PidGains::FromVector(panel[i]), c.params, {});
    SCOPED_TRACE("flight " + std::to_string(i));
    ExpectSameResult(flown[i], c.simulator.Run(alone, record));
    diverged += flown[i].status != SimulationStatus::kCompleted;
  }
  // The panel exercises lanes that end early and are refilled.
  EXPECT_GT(diverged, 0);
  EXPECT_LT(diverged, static_cast<int>(panel.size()));
}

TEST(LaneFlights, EveryFlightIsBitIdenticalToFlyingItAlone) {
  const Case seed = MakeCase(3, 0.0, 6.0);
  ExpectLanesEqualAlone(seed, GainPanel(3, 21), 5, false);
  ExpectLanesEqualAlone(seed, GainPanel(3, 21), LaneFlights::DefaultLanes(), false);
}

// The controllers at their sample on one tick share one inverse dynamics in
// lanes when their nominal models are the same; a lane whose controller has
// another model (here every third flight's nominal payload, and one flight's
// link mass) computes its own, and a controller that does not hand its
// inverse dynamics out (ZeroInputController) updates whole. Every flight is
// still the one flown alone, in 1, 5 and 16 lanes.
class NoSplitPid final : public Controller {  // the cascaded PID, updated whole
 public:
  NoSplitPid(const PidGains& g, const AerialManipulatorParameters& m) : pid_(g, m, {}) {}
  void Reset() override { pid_.Reset(); }
  ControlCommand Update(const ControllerInput& in) override { return pid_.Update(in); }
  void UpdateInto(const ControllerInput& in, ControlCommand* c) override { pid_.UpdateInto(in, c); }
  std::string Name() const override { return "no-split"; }

 private:
  CascadedPidController pid_;
};

TEST(LaneFlights, ControllersWithOtherModelsOrNoSplitFlyAsAlone) {
  const Case c = MakeCase(3, 0.0, 5.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 21);
  auto nominal = [&](int i) {
    AerialManipulatorParameters m = c.params;
    if (i % 3 == 1) m.payload_kg = 0.05;
    if (i == 4) m.links[1].mass_kg *= 1.2;
    return m;
  };
  auto make = [&](int i) -> std::unique_ptr<Controller> {
    if (i % 7 == 5) return std::make_unique<NoSplitPid>(PidGains::FromVector(panel[i]), nominal(i));
    if (i == 9) return std::make_unique<ZeroInputController>(3);
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), nominal(i), CascadedPidOptions{});
  };
  for (int lanes : {1, 5, LaneFlights::DefaultLanes()}) {
    SCOPED_TRACE(std::to_string(lanes) + " lanes");
    LaneFlights flier(c.simulator, lanes, false);
    const std::vector<SimulationResult> flown = flier.Fly(static_cast<int>(panel.size()), make);
    for (size_t i = 0; i < panel.size(); ++i) {
      SCOPED_TRACE("flight " + std::to_string(i));
      std::unique_ptr<Controller> alone = make(static_cast<int>(i));
      ExpectSameResult(flown[i], c.simulator.Run(*alone, false));
    }
  }
}

TEST(LaneFlights, PayloadEventsSplitALanesIntervalAsFlyingAloneDoes) {
  // Events between samples, on a sample, two in one interval, a drop to no
  // payload (one point mass fewer) and a pick-up from a payload carried at
  // the start: each lane carries its own flight's payload, and flights that
  // end early refill lanes, so ticks mix lanes before and after the events.
  for (double start_kg : {0.0, 0.1}) {
    Case c = MakeCase(3, start_kg, 5.0);
    Scenario s = c.simulator.scenario();
    s.payload_events = {{1.003, 0.08}, {2.0, 0.12}, {2.0004, 0.05}, {3.4567, 0.0}, {4.21, 0.15}};
    const ClosedLoopSimulator with_events(c.params, c.simulator.plant_options(), s, c.simulator.options());
    const Case events{c.params, with_events};
    ASSERT_TRUE(LaneFlights::Supports(events.simulator));
    SCOPED_TRACE("payload at the start " + std::to_string(start_kg) + " kg");
    for (int lanes : {1, 5, LaneFlights::DefaultLanes()}) {
      SCOPED_TRACE(std::to_string(lanes) + " lanes");
      ExpectLanesEqualAlone(events, GainPanel(3, 21), lanes, lanes == 5);
    }
  }
}

TEST(LaneFlights, TheTailOfThePoolIsPackedIntoTheFirstLanes) {
  // 24 flights of different lengths (most diverge) in 16 lanes: once the
  // pool is empty, flights move down into freed lanes and the right-hand
  // side is evaluated only up to the last running lane; every evaluation a
  // flight used is counted once, in a tick or given at an interval's start.
  const Case seed = MakeCase(3, 0.0, 6.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 21);
  LaneFlights flier(seed.simulator, 16, false);
  const std::vector<SimulationResult> flown = flier.Fly(static_cast<int>(panel.size()), [&](int i) {
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), seed.params, CascadedPidOptions{});
  });
  long used = 0;
  for (const SimulationResult& r : flown) used += r.derivative_evaluations;
  const LaneFlights::Usage u = flier.usage();
  EXPECT_EQ(u.running + u.given_starts, used);
  EXPECT_EQ(u.offered, u.ticks * 16);
  // Packed: every lane up to the last evaluating one holds a flight, on
  // every tick (it evaluates, or waits for its stage's phase).
  EXPECT_EQ(u.evaluated, u.running + u.waiting);
  EXPECT_LT(u.evaluated, u.offered);
  // The controllers measure exactly with the plant's own model, so every
  // interval's f(x) is formed from their terms and no tick is phase 0's.
  EXPECT_EQ(u.phase0_ticks, 0);
  EXPECT_GT(u.given_starts, 0);
  int completed = -1;
  for (size_t i = 0; i < flown.size() && completed < 0; ++i)
    if (flown[i].status == SimulationStatus::kCompleted) completed = static_cast<int>(i);
  ASSERT_GE(completed, 0);
  // A completed flight of K + 1 samples begins K intervals. Flown alone in
  // one lane: K starts given; with sensor noise (the controller's state is
  // not the plant's) none, and each is a phase-0 tick of its own instead.
  Scenario noisy_scenario = seed.simulator.scenario();
  noisy_scenario.sensor_noise.position_m = 1e-4;
  const ClosedLoopSimulator noisy(seed.params, seed.simulator.plant_options(), noisy_scenario,
                                  seed.simulator.options());
  for (const ClosedLoopSimulator* simulator : {&seed.simulator, &noisy}) {
    const bool exact = simulator == &seed.simulator;
    SCOPED_TRACE(exact ? "exact measurement" : "sensor noise");
    LaneFlights alone(*simulator, 1, false);
    const std::vector<SimulationResult> one = alone.Fly(1, [&](int) {
      return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[completed]), seed.params,
                                                     CascadedPidOptions{});
    });
    ASSERT_EQ(one[0].status, SimulationStatus::kCompleted);
    const LaneFlights::Usage a = alone.usage();
    EXPECT_EQ(a.given_starts, exact ? one[0].samples_completed - 1 : 0);
    EXPECT_EQ(a.phase0_running, exact ? 0 : one[0].samples_completed - 1);
    EXPECT_EQ(a.phase0_ticks, a.phase0_running);
    EXPECT_EQ(a.running + a.given_starts, one[0].derivative_evaluations);
    // Sensor noise aside, the same flight: noise of 0.1 mm changes its
    // numbers, not its count of samples.
    EXPECT_EQ(one[0].samples_completed, flown[completed].samples_completed);
  }
}

// Flights take turns in the lanes of fliers on several threads sharing one
// pool: parked at a slice's end while a flight that has flown less waits,
// taken up again in whichever of the flier's lanes frees, each flight still
// bit-identical to flying it alone (its step-size memory and derivative
// count carried along).
TEST(LaneFlights, FlightsTakingTurnsOnSeveralThreadsAreBitIdenticalToFlyingAlone) {
  const Case c = MakeCase(3, 0.0, 4.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 45);
  std::vector<SimulationResult> alone;
  for (const Eigen::VectorXd& g : panel) {
    CascadedPidController pid(PidGains::FromVector(g), c.params, {});
    alone.push_back(c.simulator.Run(pid, false));
  }
  for (const int fliers : {1, 2, 3}) {
    for (const int lanes : {1, 3, 8}) {
      LaneFlights::Pool pool(static_cast<int>(panel.size()));
      std::vector<SimulationResult> flown(panel.size());
      auto fly = [&] {
        LaneFlights flier(c.simulator, lanes, false);
        flier.FlyPool(pool,
                      [&](int i) {
                        return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params,
                                                                       CascadedPidOptions{});
                      },
                      &flown);
      };
      std::vector<std::thread> threads;
      for (int t = 0; t < fliers; ++t) threads.emplace_back(fly);
      for (std::thread& t : threads) t.join();
      SCOPED_TRACE(std::to_string(fliers) + " fliers, " + std::to_string(lanes) + " lanes");
      EXPECT_GT(pool.parks(), 0);  // 48 flights in at most 24 lanes: the lasting ones take turns
      for (size_t i = 0; i < panel.size(); ++i) {
        SCOPED_TRACE("flight " + std::to_string(i));
        ExpectSameResult(flown[i], alone[i]);
      }
    }
  }
}

// Turns shorten the tail: 5 flights that all complete in 4 lanes would,
// flown each to its end, leave 3 lanes idle for a whole flight (at most 5
// of 8 flights' worth of lane evaluations used). Taking turns by slices,
// the fifth flight's slices are spread over the lanes.
TEST(LaneFlights, FlightsTakingTurnsLeaveLanesIdleForAboutOneSlice) {
  const Case c = MakeCase(3, 0.0, 4.0);
  const Eigen::VectorXd set4 = PidGains::Named("set4", 3).ToVector();
  std::vector<Eigen::VectorXd> panel;
  for (int i = 0; i < 5; ++i) panel.push_back(set4 * (1.0 + 0.01 * i));
  LaneFlights flier(c.simulator, 4, false);
  const std::vector<SimulationResult> flown = flier.Fly(5, [&](int i) {
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params, CascadedPidOptions{});
  });
  for (const SimulationResult& r : flown) ASSERT_EQ(r.status, SimulationStatus::kCompleted);
  const LaneFlights::Usage u = flier.usage();
  // Running lanes over the lanes of the ticks' batches (phase 0's waits aside).
  const double used = static_cast<double>(u.running) / static_cast<double>(u.offered - u.waiting);
  EXPECT_GT(used, 0.85) << u.running << " of " << u.offered;
}

// The flights with the most work left go first. 48 flights of 8 s (sets
// 4-6 and random sets, most diverging) in 16 lanes: the longest flight
// bounds the pool's ticks (the others' work would take far fewer). Its
// work left, estimated from its evaluations per sample, keeps its lane at
// its slices' ends, so the pool ends within 5 % of its evaluations.
// Taking turns by slices flown instead, it gave way to new flights and
// the pool took 12 % more ticks than it (8,946 against 7,954).
TEST(LaneFlights, TheFlightWithTheMostWorkLeftKeepsItsLane) {
  const Case c = MakeCase(3, 0.0, 8.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 45);
  std::vector<SimulationResult> alone;
  long longest = 0;
  for (const Eigen::VectorXd& g : panel) {
    CascadedPidController pid(PidGains::FromVector(g), c.params, {});
    alone.push_back(c.simulator.Run(pid, false));
    longest = std::max(longest, alone.back().derivative_evaluations);
  }
  const int lanes = 16;
  LaneFlights flier(c.simulator, lanes, false);
  const std::vector<SimulationResult> flown = flier.Fly(static_cast<int>(panel.size()), [&](int i) {
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params, CascadedPidOptions{});
  });
  for (size_t i = 0; i < panel.size(); ++i) {
    SCOPED_TRACE("flight " + std::to_string(i));
    ExpectSameResult(flown[i], alone[i]);
  }
  const LaneFlights::Usage u = flier.usage();
  ASSERT_LT(u.running / lanes, longest * 3 / 4);  // the longest flight, not the work, bounds the ticks
  EXPECT_LE(u.ticks, longest + longest / 20) << "the longest flight: " << longest << " evaluations";
}

// A stopped pool hands out nothing more, neither new flights nor parked
// ones: the fliers return, the flights in lanes finish (as flown alone), the
// others keep their empty results.
TEST(LaneFlights, AStoppedPoolLeavesItsWaitingFlightsUnflown) {
  const Case c = MakeCase(3, 0.0, 4.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 45);
  std::atomic<int> handed_out{0};
  LaneFlights::Pool pool(static_cast<int>(panel.size()), [&] { return handed_out.load() >= 20; });
  std::vector<SimulationResult> flown(panel.size());
  LaneFlights flier(c.simulator, 4, false);
  flier.FlyPool(pool,
                [&](int i) {
                  handed_out.fetch_add(1);
                  return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params,
                                                                 CascadedPidOptions{});
                },
                &flown);
  int finished = 0;
  for (size_t i = 0; i < panel.size(); ++i) {
    if (flown[i].samples_completed == 0) continue;  // never finished (the result as constructed)
    CascadedPidController pid(PidGains::FromVector(panel[i]), c.params, {});
    SCOPED_TRACE("flight " + std::to_string(i));
    ExpectSameResult(flown[i], c.simulator.Run(pid, false));
    ++finished;
  }
  EXPECT_EQ(handed_out.load(), 20);
  EXPECT_GT(finished, 0);
  EXPECT_LT(finished, 20);  // the parked ones stay unflown
}

TEST(LaneFlights, BitIdenticalWithPayloadOneLinkRotorLimitsAndTrajectories) {
  {
    SCOPED_TRACE("payload, trajectories");
    ExpectLanesEqualAlone(MakeCase(3, 0.2, 4.0), GainPanel(3, 9), 3, true);
  }
  {
    SCOPED_TRACE("one link");
    ExpectLanesEqualAlone(MakeCase(1, 0.1, 4.0), GainPanel(1, 9), 4, false);
  }
  SCOPED_TRACE("rotor limits");
  PlantOptions limited;
  limited.rotor_limits.enabled = true;
  limited.rotor_limits.max_n = 7.0;  // hover needs 5.6 N per rotor: clips in the manoeuvres
  ExpectLanesEqualAlone(MakeCase(3, 0.0, 4.0, limited), GainPanel(3, 9), 6, false);
}

TEST(LaneFlights, ADivergingFlightLeavesItsNeighboursUntouched) {
  const Case c = MakeCase(3, 0.0, 4.0);
  const Eigen::VectorXd set4 = PidGains::Named("set4", 3).ToVector(), set6 = PidGains::Named("set6", 3).ToVector();
  Eigen::VectorXd wild = Eigen::VectorXd::Constant(set4.size(), 50.0);
  auto fly = [&](const std::vector<Eigen::VectorXd>& gains) {
    LaneFlights flier(c.simulator, 4, false);
    return flier.Fly(static_cast<int>(gains.size()), [&](int i) {
      return std::make_unique<CascadedPidController>(PidGains::FromVector(gains[i]), c.params, CascadedPidOptions{});
    });
  };
  const auto mixed = fly({set4, wild, set6, set4});
  const auto clean = fly({set4, set4, set6, set4});
  EXPECT_NE(mixed[1].status, SimulationStatus::kCompleted);
  for (int i : {0, 2, 3}) {
    SCOPED_TRACE("flight " + std::to_string(i));
    ExpectSameResult(mixed[i], clean[i]);
  }
}

TEST(LaneFlights, AFlightItsCallerEndsStopsAtASliceEndAndLeavesTheOthersAsFlownAlone) {
  const Case c = MakeCase(3, 0.0, 4.0);
  // Each manual set twice (odd and even), then random sets, most diverging.
  std::vector<Eigen::VectorXd> panel;
  for (const Eigen::VectorXd& g : GainPanel(3, 7)) {
    panel.push_back(g);
    if (panel.size() <= 6) panel.push_back(g);
  }
  const int samples = c.simulator.scenario().num_samples();
  const int slice = (samples + LaneFlights::kSlices - 1) / LaneFlights::kSlices;
  // The flight each controller flies (a freed one's address may come again).
  std::map<const Controller*, int> flight_of;
  std::vector<int> asked_at;  // the samples the caller was asked at
  LaneFlights flier(c.simulator, 4, false);
  std::vector<SimulationResult> flown(panel.size());
  LaneFlights::Pool pool(static_cast<int>(panel.size()));
  auto make = [&](int i) -> std::unique_ptr<Controller> {
    auto pid = std::make_unique<CascadedPidController>(PidGains::FromVector(panel[i]), c.params, CascadedPidOptions{});
    flight_of[pid.get()] = i;
    return pid;
  };
  flier.FlyPool(pool, make, &flown, nullptr, [&](const ClosedLoopStepper& s) {
    asked_at.push_back(s.sample_index());
    return flight_of.at(&s.controller()) % 2 == 1;  // the odd flights end
  });
  for (int k : asked_at) {
    EXPECT_EQ(k % slice, 0);
    EXPECT_GT(k, 0);
    EXPECT_LT(k, samples);
  }
  int stopped = 0;
  for (size_t i = 0; i < panel.size(); ++i) {
    SCOPED_TRACE("flight " + std::to_string(i));
    CascadedPidController alone(PidGains::FromVector(panel[i]), c.params, {});
    ClosedLoopStepper expected(c.simulator, alone, false);
    // An ended flight: flown alone to its first slice end, then stopped there.
    if (i % 2 == 1) {
      while (!expected.finished() && expected.sample_index() < slice) expected.Step();
      expected.Stop("ended early by its caller");
    } else {
      expected.RunToEnd();
    }
    ExpectSameResult(flown[i], expected.Result());
    if (flown[i].status == SimulationStatus::kStopped) {
      ++stopped;
      EXPECT_EQ(flown[i].samples_completed, slice);
      EXPECT_EQ(flown[i].diverged_at_s, slice * c.simulator.scenario().sample_time_s);
    }
  }
  EXPECT_GE(stopped, 3) << "the manual sets last past their first slice";
}

TEST(LaneFlights, AnIntegratorThatGivesUpIsItsOwnStatusWithTheScalarMessage) {
  SimulationOptions o;
  o.embedded_rk.max_steps_per_interval = 1;
  o.embedded_rk.relative_tolerance = 1e-12;
  o.embedded_rk.absolute_tolerance = 1e-14;
  const Case c = MakeCase(3, 0.0, 2.0, {}, o);
  const std::vector<Eigen::VectorXd> panel = {PidGains::Named("set6", 3).ToVector()};
  LaneFlights flier(c.simulator, 2, false);
  const auto flown = flier.Fly(1, [&](int) {
    return std::make_unique<CascadedPidController>(PidGains::FromVector(panel[0]), c.params, CascadedPidOptions{});
  });
  CascadedPidController alone(PidGains::FromVector(panel[0]), c.params, {});
  const SimulationResult r = c.simulator.Run(alone, false);
  ASSERT_EQ(r.status, SimulationStatus::kIntegratorFailed);
  EXPECT_NE(r.divergence_reason.find("1 steps taken in"), std::string::npos) << r.divergence_reason;
  ExpectSameResult(flown[0], r);
}

TEST(LaneFlights, SupportsOnlyAdaptiveEmbeddedPairsWithoutActuatorLag) {
  EXPECT_TRUE(LaneFlights::Supports(MakeCase(3, 0.0, 1.0).simulator));
  SimulationOptions rk4;
  rk4.integrator = IntegratorKind::kRk4;
  EXPECT_FALSE(LaneFlights::Supports(MakeCase(3, 0.0, 1.0, {}, rk4).simulator));
  SimulationOptions fixed;
  fixed.embedded_rk.fixed_steps_per_interval = 2;
  EXPECT_FALSE(LaneFlights::Supports(MakeCase(3, 0.0, 1.0, {}, fixed).simulator));
  PlantOptions lag;
  lag.actuator_lag.rotor_time_constant_s = 0.02;
  EXPECT_FALSE(LaneFlights::Supports(MakeCase(3, 0.0, 1.0, lag).simulator));
  EXPECT_THROW(LaneFlights(MakeCase(3, 0.0, 1.0, {}, rk4).simulator, 4, false), std::invalid_argument);
  EXPECT_THROW(LaneFlights(MakeCase(3, 0.0, 1.0).simulator, 0, false), std::invalid_argument);
  EXPECT_GE(LaneFlights::DefaultLanes(), 2);
}

TEST(LaneFlights, TheTuningBatchGivesTheSameObjectivesWithLanesAndWithout) {
  PidTuningProblem problem = test_fixtures::MakeProblem(4.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 13);
  const Eigen::MatrixXd x = PanelColumns(panel);
  ASSERT_GT(problem.lanes(), 0);
  Eigen::MatrixXd f_lanes, g_lanes, f_alone, g_alone;
  std::vector<std::uint8_t> ok_lanes, ok_alone;
  problem.EvaluateBatch(x, 2, &f_lanes, &g_lanes, &ok_lanes);
  problem.set_lanes(0);
  problem.EvaluateBatch(x, 1, &f_alone, &g_alone, &ok_alone);
  EXPECT_TRUE(f_lanes == f_alone);
  EXPECT_TRUE(g_lanes == g_alone);
  EXPECT_EQ(ok_lanes, ok_alone);
  EXPECT_THROW(problem.set_lanes(65), std::invalid_argument);
}

// The goals of a batch scored as its flights end (EvaluateGoalsInOnePool: the
// pool, then each thread combining and scoring the gain sets whose flights
// are done, loop goals too) equal those of one-at-a-time flights scored
// after the batch: two plants, a hard poles goal and a margin goal, in 1, 5
// and 16 lanes on 1 and 2 threads.
TEST(LaneFlights, GoalsScoredAsFlightsEndAreThoseScoredAfterTheBatch) {
  const Case light = MakeCase(3, 0.0, 4.0), heavy = MakeCase(3, 0.15, 4.0);
  PidTuningOptions options = SeedGoalsWithPoles();
  TuningGoal margins;
  margins.type = GoalType::kMargins;
  margins.hard = true;
  margins.gain_margin_db = 3.0;
  margins.phase_margin_rad = 0.35;
  options.goals.push_back(margins);
  std::vector<PlantCase> plants = {{"light", light.simulator, light.params}, {"heavy", heavy.simulator, light.params}};
  PidTuningProblem problem(plants, {}, options);
  const Eigen::MatrixXd x = PanelColumns(GainPanel(3, 21));
  problem.set_lanes(0);
  const std::vector<GoalEvaluation> after = problem.EvaluateGoalsBatch(x, 1, false);
  int scored = 0;
  for (const GoalEvaluation& e : after) scored += e.diverged ? 0 : 1;
  EXPECT_GT(scored, 2);  // some gain sets have their loop goals scored
  for (const int lanes : {1, 5, 16})
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(std::to_string(lanes) + " lanes, " + std::to_string(threads) + " threads");
      problem.set_lanes(lanes);
      const std::vector<GoalEvaluation> pooled = problem.EvaluateGoalsBatch(x, threads, false);
      ASSERT_EQ(pooled.size(), after.size());
      for (size_t k = 0; k < after.size(); ++k) {
        SCOPED_TRACE("gain set " + std::to_string(k));
        EXPECT_EQ(pooled[k].diverged, after[k].diverged);
        EXPECT_TRUE(pooled[k].goal_values == after[k].goal_values) << pooled[k].goal_values.transpose() << "\n"
                                                                    << after[k].goal_values.transpose();
        EXPECT_EQ(pooled[k].worst_plant, after[k].worst_plant);
        ASSERT_EQ(pooled[k].runs.size(), 2u);
        for (int p = 0; p < 2; ++p) ExpectSameResult(pooled[k].runs[p], after[k].runs[p]);
      }
    }
}

// Several problems' batches flown by one team (EvaluateGoalsOfEach, as sera
// validate flies its scenarios) give each problem's own batch goals: three
// problems of other plants and durations, one of two plant cases, a hard
// poles goal, in 5 and 16 lanes on 1 and 2 threads.
TEST(LaneFlights, ProblemsFlownByOneTeamGiveEachProblemsOwnGoals) {
  const Case light = MakeCase(3, 0.0, 4.0), heavy = MakeCase(3, 0.15, 3.0), longer = MakeCase(3, 0.05, 6.0);
  const PidTuningOptions options = SeedGoalsWithPoles();
  PidTuningProblem a({{"light", light.simulator, light.params}}, {}, options);
  PidTuningProblem b({{"heavy", heavy.simulator, light.params}, {"light", light.simulator, light.params}}, {}, options);
  PidTuningProblem c({{"longer", longer.simulator, light.params}}, {}, options);
  const std::vector<PidTuningProblem*> problems = {&a, &b, &c};
  const Eigen::MatrixXd x = PanelColumns(GainPanel(3, 21));
  std::vector<std::vector<GoalEvaluation>> alone;
  for (PidTuningProblem* p : problems) {
    p->set_lanes(0);
    alone.push_back(p->EvaluateGoalsBatch(x, 1, false));
  }
  EXPECT_FALSE(alone[0][0].goal_values == alone[2][0].goal_values);  // the problems' goals differ
  for (const int lanes : {5, 16})
    for (const int threads : {1, 2}) {
      SCOPED_TRACE(std::to_string(lanes) + " lanes, " + std::to_string(threads) + " threads");
      for (PidTuningProblem* p : problems) p->set_lanes(lanes);
      const std::vector<std::vector<GoalEvaluation>> team =
          PidTuningProblem::EvaluateGoalsOfEach({&a, &b, &c}, x, threads);
      ASSERT_EQ(team.size(), 3u);
      for (size_t i = 0; i < 3; ++i) {
        ASSERT_EQ(team[i].size(), alone[i].size());
        for (size_t k = 0; k < alone[i].size(); ++k) {
          SCOPED_TRACE("problem " + std::to_string(i) + ", gain set " + std::to_string(k));
          EXPECT_EQ(team[i][k].diverged, alone[i][k].diverged);
          EXPECT_TRUE(team[i][k].goal_values == alone[i][k].goal_values);
          ASSERT_EQ(team[i][k].runs.size(), alone[i][k].runs.size());
          for (size_t p = 0; p < alone[i][k].runs.size(); ++p) ExpectSameResult(team[i][k].runs[p], alone[i][k].runs[p]);
        }
      }
    }
}

// Of a panel's evaluations flown alone: the first gain set that completes,
// then three that diverge (fewer where the panel has fewer).
std::vector<Eigen::Index> OneCompletingThreeDiverging(const std::vector<GoalEvaluation>& alone) {
  std::vector<Eigen::Index> columns;
  for (size_t k = 0; k < alone.size() && columns.empty(); ++k)
    if (!alone[k].diverged) columns.push_back(static_cast<Eigen::Index>(k));
  for (size_t k = 0; k < alone.size() && !columns.empty() && columns.size() < 4; ++k)
    if (alone[k].diverged) columns.push_back(static_cast<Eigen::Index>(k));
  return columns;
}

// One gain set that flies on for 12 s beside three that diverge at once (of
// GainPanel(3, 21), scored one at a time in alone), for a problem set to one
// lane per thread: a thread whose flights are done has the others' to wait
// for. columns has fewer than 4 entries (and x none) where the panel lacks them.
struct OneFlyingOnBesideThreeDiverging {
  explicit OneFlyingOnBesideThreeDiverging(const PidTuningOptions& options)
      : light(MakeCase(3, 0.0, 12.0)), problem({{"light", light.simulator, light.params}}, {}, options) {
    const Eigen::MatrixXd panel = PanelColumns(GainPanel(3, 21));
    problem.set_lanes(0);
    alone = problem.EvaluateGoalsBatch(panel, 1, false);
    columns = OneCompletingThreeDiverging(alone);
    if (columns.size() == 4) x = panel(Eigen::all, columns);
    problem.set_lanes(1);
  }
  Case light;
  PidTuningProblem problem;
  std::vector<GoalEvaluation> alone;
  std::vector<Eigen::Index> columns;
  Eigen::MatrixXd x;
};

// A thread whose flights are done forms the loop goals of the gain sets
// still flying in another thread's lanes (they need the gains alone): one
// gain set that flies on for 12 s while the others diverge at once, in one
// lane per thread on two threads. The goals equal those scored after the
// batch, and the loop goals were formed ahead. (Whether the second thread
// runs while the first flies is the scheduler's: under load it may not, so
// the batch is flown until it has, at most 40 times.)
TEST(LaneFlights, LoopGoalsFormedWhileTheirFlightsFlyAreThoseScoredAfter) {
  OneFlyingOnBesideThreeDiverging batch(SeedGoalsWithPoles());
  PidTuningProblem& problem = batch.problem;
  const std::vector<GoalEvaluation>& alone = batch.alone;
  const std::vector<Eigen::Index>& columns = batch.columns;
  const Eigen::MatrixXd& x = batch.x;
  ASSERT_EQ(columns.size(), 4u);
  ASSERT_EQ(problem.loop_scores_formed_ahead(), 0);
  for (int repeat = 0; repeat < 40 && problem.loop_scores_formed_ahead() == 0; ++repeat) {
    const std::vector<GoalEvaluation> pooled = problem.EvaluateGoalsBatch(x, 2, false);
    for (int j = 0; j < 4; ++j) {
      const GoalEvaluation& a = alone[static_cast<size_t>(columns[j])];
      EXPECT_EQ(pooled[j].diverged, a.diverged);
      EXPECT_TRUE(pooled[j].goal_values == a.goal_values) << pooled[j].goal_values.transpose() << "\n"
                                                          << a.goal_values.transpose();
    }
  }
  EXPECT_GT(problem.loop_scores_formed_ahead(), 0);
}

// The pool's waiting time: a thread whose flights are done waits for the
// other's (a flight that completes beside three that diverge early, one lane
// per thread, no loop goal to form meanwhile); on one thread nothing waits.
// The wait fits in the threads' wall time. (Whether the second thread runs
// beside the first is the scheduler's, so the batch is flown until a wait
// is seen, at most 40 times.)
TEST(LaneFlights, ThePoolCountsTheTimeAThreadWaitsForAnother) {
  OneFlyingOnBesideThreeDiverging batch({});
  PidTuningProblem& problem = batch.problem;
  const Eigen::MatrixXd& x = batch.x;
  ASSERT_EQ(batch.columns.size(), 4u);
  problem.EvaluateGoalsBatch(x, 1, false);
  EXPECT_EQ(problem.pool_seconds_waiting(), 0.0);
  double wall_s = 0.0;  // of the two-thread batches
  for (int repeat = 0; repeat < 40 && problem.pool_seconds_waiting() == 0.0; ++repeat) {
    const auto start = std::chrono::steady_clock::now();
    problem.EvaluateGoalsBatch(x, 2, false);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_LE(problem.pool_seconds_waiting(), 2.0 * wall_s);
  }
  EXPECT_GT(problem.pool_seconds_waiting(), 0.0);
}

TEST(LaneFlights, ThePoolGivesOneAtATimesResultsForAnyLaneAndThreadCount) {
  // One generation's pool: sets 4-6 and random sets (most diverge), flown
  // from one queue by every thread's lanes, against each flown alone on one
  // thread: bit-identical results in 1, 5 and 16 lanes on 1 and 2 threads.
  PidTuningProblem problem = test_fixtures::MakeProblem(4.0);
  const std::vector<Eigen::VectorXd> panel = GainPanel(3, 21);
  const Eigen::MatrixXd x = PanelColumns(panel);
  problem.set_lanes(0);
  const std::vector<SimulationResult> alone = problem.SimulateBatch(x, 1, false);
  const long diverged = std::count_if(alone.begin(), alone.end(),
                                      [](const SimulationResult& r) { return r.status != SimulationStatus::kCompleted; });
  EXPECT_GT(diverged, 0);  // the panel ends lanes early
  EXPECT_LT(diverged, static_cast<long>(panel.size()));
  for (const int lanes : {1, 5, 16}) {
    for (const int threads : {1, 2}) {
      problem.set_lanes(lanes);
      const std::vector<SimulationResult> pooled = problem.SimulateBatch(x, threads, false);
      ASSERT_EQ(pooled.size(), alone.size());
      for (size_t i = 0; i < alone.size(); ++i) {
        SCOPED_TRACE(std::to_string(lanes) + " lanes, " + std::to_string(threads) + " threads, flight " +
                     std::to_string(i));
        ExpectSameResult(pooled[i], alone[i]);
      }
    }
  }
}

TEST(LaneFlights, ASmallPoolIsSharedBetweenThreadsInWholeBatches) {
  PidTuningProblem problem = test_fixtures::MakeProblem(1.0);
  const int w = models::FixedLinkDynamics::LaneWidth();
  problem.set_lanes(4 * w);
  EXPECT_EQ(problem.LanesPerThread(100 * w, 2), 4 * w);  // a large pool: every lane
  EXPECT_EQ(problem.LanesPerThread(4 * w, 2), 2 * w);    // half each
  EXPECT_EQ(problem.LanesPerThread(3 * w, 2), w);        // 1.5 batches each: one whole batch
  EXPECT_EQ(problem.LanesPerThread(3, 2), w);            // never below one batch (scalar code)
  EXPECT_EQ(problem.LanesPerThread(8 * w, 1), 4 * w);
  problem.set_lanes(5);
  EXPECT_EQ(problem.LanesPerThread(100, 2), 5);  // the user's count is the most
}

TEST(LaneFlights, TheDefaultLaneCountGrowsByABatchForALargeShare) {
  PidTuningProblem problem = test_fixtures::MakeProblem(1.0);
  problem.set_lanes(-1);
  const int w = models::FixedLinkDynamics::LaneWidth(), lanes = LaneFlights::DefaultLanes();
  ASSERT_EQ(problem.lanes(), lanes);
  const int grow = PidTuningProblem::kFlightsPerLaneToGrow * (lanes + w);  // the share from which it grows
  EXPECT_EQ(problem.LanesPerThread(2 * grow, 2), lanes + w);
  EXPECT_EQ(problem.LanesPerThread(grow, 1), lanes + w);
  EXPECT_EQ(problem.LanesPerThread(grow - 1, 1), lanes);
  EXPECT_EQ(problem.LanesPerThread(2 * (grow - 1), 2), lanes);
  EXPECT_EQ(problem.LanesPerThread(1000 * w, 1), lanes + w);  // one batch more, never two
  problem.set_lanes(lanes);  // the same count, chosen: never grown
  EXPECT_EQ(problem.LanesPerThread(1000 * w, 1), lanes);
  EXPECT_THROW(problem.set_lanes(-2), std::invalid_argument);
  EXPECT_THROW(problem.set_lanes(65), std::invalid_argument);
  // Chosen in the simulation options (the config's simulation.lanes, the
  // command line's --lanes): never grown either.
  Scenario scenario = Scenario::Seed(3);
  scenario.duration_s = 1.0;
  SimulationOptions options;
  options.lanes = lanes;
  const auto params = models::AerialManipulatorParameters::Seed();
  const PidTuningProblem chosen(ClosedLoopSimulator(params, {}, scenario, options), params, {}, {});
  EXPECT_EQ(chosen.LanesPerThread(1000 * w, 1), lanes);
  options.lanes = -1;
  const PidTuningProblem by_default(ClosedLoopSimulator(params, {}, scenario, options), params, {}, {});
  EXPECT_EQ(by_default.LanesPerThread(1000 * w, 1), lanes + w);
}

}  // namespace
}  // namespace sera::tuning
