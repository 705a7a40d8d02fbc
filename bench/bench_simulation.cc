// Wall time of one 32 s closed-loop flight of the seed's case (Table 5.1
// plant, §5.5 scenario) for each integrator setting, with the accuracy of G1
// and G2 over a panel of gain sets against RK4 at 400 steps per sample:
// sets 4, 5, 6, the front of a default tuning (NSGA-II, Table 5.2) and random
// gain sets in the Table 5.2 box that fly; max and median relative errors,
// over every flying member and over those whose G1 and G2 the reference
// determines (RK4 at 200 and 400 steps per sample agree to 1e-9).
// Then the per-sample cost: one right-hand side, one controller update, one
// metrics update, and a whole sample of the default loop. Prints JSON with the
// load average before and after.
//
// Usage: bench_simulation [repeats=15] [random_sets=100] [threads=2] [front=1]
//        bench_simulation per-sample [repeats=15]   (only the per-sample costs)
//   threads: OpenMP threads for the panel's reference and accuracy runs
//   (the timed flights always run on one thread).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <omp.h>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/solvers/nsga2.h"
#include "bench/bench_common.h"
#include "bench/seed_case.h"
#include "sera/tuning/cascaded_pid_controller.h"
#include "sera/tuning/closed_loop_stepper.h"
#include "sera/tuning/lane_flights.h"
#include "sera/tuning/online_metrics.h"
#include "sera/tuning/pid_tuning_problem.h"

using namespace sera;
using Clock = std::chrono::steady_clock;

using sera::bench::LoadAverage;
using sera::bench::Median;
using sera::bench::NanosecondsPer;

namespace {

double Max(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

int CountAbove(const std::vector<double>& v, double bound) {
  return static_cast<int>(std::count_if(v.begin(), v.end(), [&](double e) { return e > bound; }));
}

struct Setting {
  std::string name;
  tuning::IntegratorKind kind;
  int rk4_steps = 4;
  double rtol = 1e-7;
  double atol = 1e-9;
};

tuning::SimulationOptions OptionsFor(const tuning::SimulationOptions& base, const Setting& s) {
  tuning::SimulationOptions o = base;
  o.integrator = s.kind;
  if (s.kind == tuning::IntegratorKind::kRk4) o.rk4.steps_per_interval = s.rk4_steps;
  o.cvode.relative_tolerance = s.rtol;
  o.cvode.absolute_tolerance = s.atol;
  o.embedded_rk.relative_tolerance = s.rtol;
  o.embedded_rk.absolute_tolerance = s.atol;
  o.arkode.relative_tolerance = s.rtol;
  o.arkode.absolute_tolerance = s.atol;
  o.record_trajectory = false;
  return o;
}

struct Flight {
  bool completed = false;
  double g1 = 0.0, g2 = 0.0;
  long evaluations = 0;
};

Flight Fly(const bench::SeedCase& config, const tuning::SimulationOptions& options,
           const Eigen::VectorXd& gains) {
  const tuning::ClosedLoopSimulator sim(config.plant, config.plant_options, config.scenario, options);
  tuning::CascadedPidController pid(tuning::PidGains::FromVector(gains), config.nominal_model,
                                    config.controller_options);
  const tuning::SimulationResult r = sim.Run(pid, false);
  return {r.status == tuning::SimulationStatus::kCompleted, r.metrics.g1, r.metrics.g2, r.derivative_evaluations};
}

// CPU time of the calling thread (s): on a shared machine it counts only the
// time this thread ran, so it is the steadier figure when the load is high.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}


}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "--help") {
    std::cout << "usage: bench_simulation [repeats=15] [random_sets=100] [threads=2] [front=1]\n"
                 "       bench_simulation per-sample [repeats=15]\n";
    return 0;
  }
  const bool only_per_sample = argc > 1 && std::string(argv[1]) == "per-sample";
  if (only_per_sample) {
    --argc;
    ++argv;
  }
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
  const int random_sets = argc > 2 ? std::max(0, std::atoi(argv[2])) : 100;
  const int threads = argc > 3 ? std::max(1, std::atoi(argv[3])) : 2;
  const bool with_front = argc > 4 ? std::atoi(argv[4]) != 0 : true;
  const bench::SeedCase config;
  const int n = config.plant.num_links();
  nlohmann::json out;
  out["load_average_at_start"] = LoadAverage();
  out["scenario"] = "seed 5.5, Table 5.1 plant, 32 s at 0.02 s (1600 samples)";
  out["reference"] = "rk4 with 400 steps per sample";
  out["default_integrator"] = tuning::ToString(config.simulation.integrator);

  const std::vector<Setting> settings = {
      {"rk4-1", tuning::IntegratorKind::kRk4, 1},
      {"rk4-2", tuning::IntegratorKind::kRk4, 2},
      {"rk4-4", tuning::IntegratorKind::kRk4, 4},
      {"dp54-1e-5", tuning::IntegratorKind::kDp54, 0, 1e-5, 1e-7},
      {"dp54-1e-6", tuning::IntegratorKind::kDp54, 0, 1e-6, 1e-8},
      {"dp54-1e-7", tuning::IntegratorKind::kDp54, 0, 1e-7, 1e-9},
      {"dp54-1e-8", tuning::IntegratorKind::kDp54, 0, 1e-8, 1e-10},
      {"bs32-1e-6", tuning::IntegratorKind::kBs32, 0, 1e-6, 1e-8},
      {"arkode-dp745-1e-6", tuning::IntegratorKind::kArkodeDp745, 0, 1e-6, 1e-8},
      {"arkode-dp745-1e-7", tuning::IntegratorKind::kArkodeDp745, 0, 1e-7, 1e-9},
      {"arkode-dp745-1e-8", tuning::IntegratorKind::kArkodeDp745, 0, 1e-8, 1e-10},
      {"cvode-adams-1e-8", tuning::IntegratorKind::kCvodeAdams, 0, 1e-8, 1e-10},
  };

  // The panel.
  if (!only_per_sample) {
  struct Member {
    std::string group;
    Eigen::VectorXd gains;
  };
  std::vector<Member> panel;
  for (const std::string name : {"set4", "set5", "set6"}) panel.push_back({name, tuning::PidGains::Named(name, n).ToVector()});
  if (with_front) {
    const auto t0 = Clock::now();
    const tuning::PidTuningProblem problem(config.MakeSimulator(), config.nominal_model, config.controller_options, {});
    solvers::Nsga2Options nsga;
    nsga.num_threads = threads;
    const solvers::Summary summary = solvers::Nsga2(nsga).Solve(problem);
    for (const auto& s : summary.solutions) panel.push_back({"front", s.x});
    out["panel_front_size"] = summary.solutions.size();
    out["panel_front_tuning_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  {
    // Uniform in the Table 5.2 box [0, 50]^27, kept when the default flight completes.
    std::mt19937_64 rng(20261215);
    std::uniform_real_distribution<double> gain(0.0, 50.0);
    tuning::SimulationOptions check = config.simulation;
    check.record_trajectory = false;
    int drawn = 0, kept = 0;
    while (kept < random_sets && drawn < 200000) {
      Eigen::VectorXd x(3 * (6 + n));
      for (int i = 0; i < x.size(); ++i) x[i] = gain(rng);
      ++drawn;
      if (Fly(config, check, x).completed) {
        panel.push_back({"random", x});
        ++kept;
      }
    }
    out["panel_random_drawn"] = drawn;
    out["panel_random_flying"] = kept;
  }
  const int members = static_cast<int>(panel.size());

  // Reference G1, G2 per member.
  Setting reference_setting{"rk4-400", tuning::IntegratorKind::kRk4, 400};
  std::vector<Flight> reference(members);
  {
    const auto t0 = Clock::now();
    const auto options = OptionsFor(config.simulation, reference_setting);
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (int m = 0; m < members; ++m) reference[m] = Fly(config, options, panel[m].gains);
    out["reference_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  // Is the reference itself converged? RK4 at half the steps has 16x its
  // error, so a member whose G1 or G2 moves by more than 1e-9 between the two
  // is not determined to 1e-6 by any integrator here (a flight near a
  // stability boundary, where round-off-sized differences grow): it is
  // reported apart instead of counted as an integrator error.
  std::vector<bool> determined(members);
  {
    const auto options = OptionsFor(config.simulation, Setting{"rk4-200", tuning::IntegratorKind::kRk4, 200});
    std::vector<Flight> half(members);
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (int m = 0; m < members; ++m) half[m] = Fly(config, options, panel[m].gains);
    int undetermined = 0;
    nlohmann::json which;
    for (int m = 0; m < members; ++m) {
      const Flight& a = reference[m];
      const Flight& b = half[m];
      determined[m] = a.completed && b.completed && std::abs(a.g1 - b.g1) <= 1e-9 * a.g1 &&
                      std::abs(a.g2 - b.g2) <= 1e-9 * a.g2;
      if (!determined[m] && a.completed) {
        ++undetermined;
        which.push_back({{"member", m}, {"group", panel[m].group}, {"g1_rk4_400", a.g1}, {"g1_rk4_200", b.g1},
                         {"g2_rk4_400", a.g2}, {"g2_rk4_200", b.g2}});
      }
    }
    out["reference_undetermined_members"] = undetermined;
    out["reference_undetermined"] = which;
  }

  for (const Setting& s : settings) {
    const auto options = OptionsFor(config.simulation, s);
    std::vector<Flight> flights(members);
#pragma omp parallel for schedule(dynamic) num_threads(threads)
    for (int m = 0; m < members; ++m) flights[m] = Fly(config, options, panel[m].gains);
    std::vector<double> e1, e2, d1, d2;  // every flying member; the determined ones
    int status_mismatch = 0;
    long evaluations = 0;
    nlohmann::json per_group;
    for (int m = 0; m < members; ++m) {
      if (flights[m].completed != reference[m].completed) ++status_mismatch;
      if (!(flights[m].completed && reference[m].completed)) continue;
      e1.push_back(std::abs(flights[m].g1 - reference[m].g1) / reference[m].g1);
      e2.push_back(std::abs(flights[m].g2 - reference[m].g2) / reference[m].g2);
      if (determined[m]) d1.push_back(e1.back()), d2.push_back(e2.back());
      evaluations += flights[m].evaluations;
      if (panel[m].group.rfind("set", 0) == 0) per_group[panel[m].group] = {{"g1_relative_error", e1.back()}, {"g2_relative_error", e2.back()}};
    }
    // Timing: the seed's case (set 4, the default gains) on one thread, and sets 5, 6.
    nlohmann::json times;
    for (int m = 0; m < 3; ++m) {
      std::vector<double> ms, cpu_ms;
      Flight f;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = Clock::now();
        const double c0 = ThreadCpuSeconds();
        f = Fly(config, options, panel[m].gains);
        cpu_ms.push_back(1e3 * (ThreadCpuSeconds() - c0));
        ms.push_back(1e3 * std::chrono::duration<double>(Clock::now() - t0).count());
      }
      times[panel[m].group] = {{"median_ms", Median(ms)},
                               {"min_ms", *std::min_element(ms.begin(), ms.end())},
                               {"median_thread_cpu_ms", Median(cpu_ms)},
                               {"derivative_evaluations", f.evaluations}};
    }
    out["settings"].push_back({{"integrator", s.name},
                               {"ms_per_flight", times},
                               {"panel_members_compared", e1.size()},
                               {"panel_status_mismatches", status_mismatch},
                               {"g1_relative_error_max", e1.empty() ? NAN : *std::max_element(e1.begin(), e1.end())},
                               {"g1_relative_error_median", Median(e1)},
                               {"g2_relative_error_max", e2.empty() ? NAN : *std::max_element(e2.begin(), e2.end())},
                               {"g2_relative_error_median", Median(e2)},
                               {"determined_members", d1.size()},
                               {"determined_g1_relative_error_max", Max(d1)},
                               {"determined_g1_relative_error_median", Median(d1)},
                               {"determined_g1_above_1e-6", CountAbove(d1, 1e-6)},
                               {"determined_g2_relative_error_max", Max(d2)},
                               {"determined_g2_relative_error_median", Median(d2)},
                               {"determined_g2_above_1e-6", CountAbove(d2, 1e-6)},
                               {"named_sets", per_group},
                               {"mean_derivative_evaluations_per_sample",
                                e1.empty() ? NAN : double(evaluations) / e1.size() / (config.scenario.num_samples())}});
    std::cerr << s.name << " done\n";
  }
  }

  // Per-sample breakdown with the default settings (seed's case, set 4).
  {
    tuning::PlantDynamics plant(config.plant, config.plant_options);
    Eigen::VectorXd x = plant.InitialState(config.scenario.initial_q, config.scenario.initial_qd), xd(x.size());
    plant.SetCommand(plant.model().HoverInput(config.scenario.initial_q));
    const int count = 200000;
    const double rhs_ns = NanosecondsPer(count, [&](int) {
      x[0] += 1e-12;
      plant.Derivative(0.0, x, xd);
    });
    // The bare acceleration, one state at a time and kLanes states in SIMD lanes.
    const models::FixedLinkDynamics dynamics(config.plant);
    const int dofs = static_cast<int>(config.scenario.initial_q.size()), inputs = dofs - 2;
    constexpr int kLanes = 16;
    std::vector<double> lq(dofs * kLanes), lqd(dofs * kLanes, 0.1), lw(inputs * kLanes, 0.0), lqdd(dofs * kLanes);
    for (int i = 0; i < dofs; ++i)
      for (int l = 0; l < kLanes; ++l) lq[i * kLanes + l] = config.scenario.initial_q[i] + 1e-3 * l;
    for (int l = 0; l < kLanes; ++l) lw[l] = 30.0;
    double one_q[12], one_qd[12], one_w[10], one_qdd[12];
    for (int i = 0; i < dofs; ++i) one_q[i] = lq[i * kLanes], one_qd[i] = lqd[i * kLanes];
    for (int i = 0; i < inputs; ++i) one_w[i] = lw[i * kLanes];
    const double acceleration_ns = NanosecondsPer(count, [&](int) {
      one_q[0] += 1e-12;
      dynamics.Acceleration(one_q, one_qd, one_w, one_qdd);
    });
    const double lanes_ns = NanosecondsPer(count / kLanes, [&](int) {
      lq[0] += 1e-12;
      dynamics.AccelerationLanes(lq.data(), lqd.data(), lw.data(), lqdd.data(), kLanes);
    }) / kLanes;
    tuning::CascadedPidController pid(config.gains, config.nominal_model, config.controller_options);
    tuning::ReferenceSample ref = config.scenario.Sample(0.0);
    const Eigen::VectorXd q = config.scenario.initial_q, qd = config.scenario.initial_qd;
    tuning::ControlCommand command;
    double sink = 0.0;
    const double controller_ns = NanosecondsPer(count, [&](int i) {
      pid.UpdateInto({i, 0.02 * i, 0.02, q, qd, ref}, &command);
      sink += command.w[0];
    });
    tuning::OnlineMetrics metrics(q.tail(n), {});
    Eigen::VectorXd reference_row = q, w = command.w;
    const Eigen::Vector4d forces = Eigen::Vector4d::Ones();
    const double metrics_ns = NanosecondsPer(count, [&](int i) {
      reference_row[0] = 1e-9 * i;
      metrics.Add(0.02 * i, q, reference_row, w, &forces);
    });
    const double reference_ns = NanosecondsPer(count, [&](int i) {
      config.scenario.Sample(0.02 * i, &ref);
      sink += ref.position[0];
    });
    const auto sim = config.MakeSimulator();
    tuning::CascadedPidController flight_pid(config.gains, config.nominal_model, config.controller_options);
    tuning::ClosedLoopStepper loop(sim, flight_pid, false);
    loop.RunToEnd();
    const auto r = loop.Result();
    const double per_sample_evaluations = double(r.derivative_evaluations) / config.scenario.num_samples();
    std::vector<double> flight_us, flight_cpu_us;
    for (int rep = 0; rep < repeats; ++rep) {
      loop.Reset();
      const auto t0 = Clock::now();
      const double c0 = ThreadCpuSeconds();
      loop.RunToEnd();
      flight_cpu_us.push_back(1e6 * (ThreadCpuSeconds() - c0));
      flight_us.push_back(1e6 * std::chrono::duration<double>(Clock::now() - t0).count());
    }
    const double sample_ns = 1e3 * Median(flight_us) / (config.scenario.num_samples() + 1);
    // Whole flights in SIMD lanes (LaneFlights, as the tuner flies a
    // population) against one at a time: 48 flights cycling through sets 4,
    // 5, 6, on this thread; the results are bit-identical (tested).
    const int lane_flights = 48, lanes = tuning::LaneFlights::DefaultLanes();
    const std::vector<tuning::PidGains> sets = {tuning::PidGains::Named("set4", n), tuning::PidGains::Named("set5", n),
                                                tuning::PidGains::Named("set6", n)};
    auto make = [&](int i) {
      return std::make_unique<tuning::CascadedPidController>(sets[i % 3], config.nominal_model, config.controller_options);
    };
    std::vector<double> in_lanes_ms, alone_ms;
    for (int rep = 0; rep < std::max(3, repeats / 5); ++rep) {
      double c0 = ThreadCpuSeconds();
      tuning::LaneFlights flier(sim, lanes, false);
      const auto flown = flier.Fly(lane_flights, make);
      in_lanes_ms.push_back(1e3 * (ThreadCpuSeconds() - c0) / lane_flights);
      c0 = ThreadCpuSeconds();
      for (int i = 0; i < lane_flights; ++i) sink += sim.Run(*make(i), false).metrics.g1;
      alone_ms.push_back(1e3 * (ThreadCpuSeconds() - c0) / lane_flights);
      sink += flown[0].metrics.g1;
    }
    out["per_sample"] = {{"integrator", tuning::ToString(config.simulation.integrator)},
                         {"right_hand_side_ns", rhs_ns},
                         {"acceleration_ns", acceleration_ns},
                         {"acceleration_in_16_simd_lanes_ns_per_state", lanes_ns},
                         {"derivative_evaluations_per_sample", per_sample_evaluations},
                         {"right_hand_sides_ns_per_sample", rhs_ns * per_sample_evaluations},
                         {"controller_update_ns", controller_ns},
                         {"metrics_update_ns", metrics_ns},
                         {"reference_sample_ns", reference_ns},
                         {"whole_sample_ns", sample_ns},
                         {"rest_ns (integrator arithmetic, checks, stepping)",
                          sample_ns - rhs_ns * per_sample_evaluations - controller_ns - metrics_ns - reference_ns},
                         {"flight_ms_default", 1e-3 * Median(flight_us)},
                         {"flight_thread_cpu_ms_default", 1e-3 * Median(flight_cpu_us)},
                         {"flight_min_ms_default", 1e-3 * *std::min_element(flight_us.begin(), flight_us.end())},
                         {"lane_instruction_set", models::FixedLinkDynamics::LaneInstructionSet()},
                         {"lanes", lanes},
                         {"sets_4_5_6_thread_cpu_ms_per_flight_in_lanes", Median(in_lanes_ms)},
                         {"sets_4_5_6_thread_cpu_ms_per_flight_one_at_a_time", Median(alone_ms)},
                         {"lanes_speed_up", Median(alone_ms) / Median(in_lanes_ms)}};
    out["sink"] = sink + xd[0];
  }
  out["links"] = n;
  out["load_average_at_end"] = LoadAverage();
  std::cout << out.dump(2) << "\n";
}
