// The linearised sampled closed loop (tuning/closed_loop_analysis.h) against
// the nonlinear loop it linearises, the seed's continuous-time Routh
// analysis and Octave's control package.
#include "sera/tuning/closed_loop_analysis.h"

#include <cmath>
#include <complex>
#include <filesystem>
#include <functional>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "sera/solvers/rk4_integrator.h"
#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/state_space_text.h"
#include "tests/common/cli_run.h"

namespace sera::tuning {
namespace {

using toolbox::SimulationConfig;

struct Loop {
  SimulationConfig config;
  PidGains gains;
  ClosedLoopLinearizer linearizer;
  ClosedLoopModel model;
  Loop(SimulationConfig c, PidGains g, double sample_time_s)
      : config(std::move(c)),
        gains(std::move(g)),
        linearizer(config.plant, config.plant_options, config.nominal_model, config.controller_options,
                   HoverPoint(config.scenario, config.nominal_model, config.controller_options), sample_time_s),
        model(linearizer.Linearize(gains)) {}
};

Loop DefaultLoop() {
  SimulationConfig c = toolbox::DefaultSimulationConfig();
  PidGains g = c.gains;
  return Loop(std::move(c), std::move(g), 0.02);
}
Loop SeedLoop(const std::string& set, double sample_time_s = 0.02) {
  return Loop(toolbox::SeedCaseConfig(), PidGains::Named(set, 3), sample_time_s);
}

// The nonlinear loop itself (the controller, the plant integrated by RK4 at
// 100 steps per sample) from the operating point plus dX, one deviation X(k)
// per sample. `alter` may change the command (a scaled loop).
using Alter = std::function<void(const Eigen::Vector2d& asked, Eigen::Vector2d* tilt, ControlCommand* command)>;
std::vector<Eigen::VectorXd> Fly(const Loop& loop, const Eigen::VectorXd& dx, int samples, const Alter& alter = {}) {
  const LinearizationPoint& p = loop.linearizer.point();
  const int dofs = loop.config.plant.dofs(), nx = 2 * dofs;
  const double ts = loop.model.sample_time_s;
  CascadedPidController pid(loop.gains, loop.config.nominal_model, loop.config.controller_options);
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(dofs + 2);
  z0.tail<2>() = p.q.segment<2>(3);
  Eigen::VectorXd z = z0;
  for (size_t k = 0; k < loop.model.controller_states.size(); ++k) z[loop.model.controller_states[k]] += dx[nx + k];
  pid.SetLinearState(z);
  PlantDynamics plant(loop.config.plant, loop.config.plant_options);
  Eigen::VectorXd x = plant.InitialState(p.q + dx.head(dofs), p.qd + dx.segment(dofs, dofs));
  solvers::Rk4Integrator rk4(solvers::Rk4Options{.steps_per_interval = 100});
  std::vector<Eigen::VectorXd> out;
  for (int k = 0; k <= samples; ++k) {
    Eigen::VectorXd X(dx.size());
    X.head(dofs) = x.head(dofs) - p.q;
    X.segment(dofs, dofs) = x.segment(dofs, dofs) - p.qd;
    const Eigen::VectorXd zk = pid.LinearState();
    for (size_t i = 0; i < loop.model.controller_states.size(); ++i) {
      const int j = loop.model.controller_states[i];
      X[nx + i] = zk[j] - z0[j];
    }
    out.push_back(X);
    if (k == samples || !X.allFinite() || X.norm() > 1.0) break;  // diverging: enough seen
    const Eigen::VectorXd q = x.head(dofs), qd = x.segment(dofs, dofs);
    const ControllerInput in{k + 1, p.t_s, ts, q, qd, p.reference};
    ControlCommand command;
    if (alter) {
      // Two passes: the position loop's tilt first, then the altered tilt flown.
      CascadedPidController probe = pid;
      Eigen::Vector2d asked = probe.UpdateWithTilt(in, Eigen::Vector2d::Zero(), &command);
      Eigen::Vector2d tilt = asked;
      alter(asked, &tilt, nullptr);
      pid.UpdateWithTilt(in, tilt, &command);
      alter(asked, nullptr, &command);
    } else {
      pid.UpdateInto(in, &command);
    }
    plant.SetCommand(command.w);
    rk4.Integrate(plant, 0.0, ts, x);
  }
  return out;
}

// The least-squares slope of ln|p(k)| over k: ln|z| of the mode whose left
// eigenvector projects X(k) to p(k) = c z^k.
double FittedLogRate(const std::vector<Eigen::VectorXd>& xs, const Eigen::RowVectorXcd& left, int from) {
  double sk = 0, sy = 0, skk = 0, sky = 0;
  int n = 0;
  for (int k = from; k < static_cast<int>(xs.size()); ++k, ++n) {
    const double y = std::log(std::abs((left * xs[k].cast<std::complex<double>>()).value()));
    sk += k, sy += y, skk += double(k) * k, sky += k * y;
  }
  return (n * sky - sk * sy) / (n * skk - sk * sk);
}

// Perturbs along the slowest mode and fits its rate in the nonlinear flight.
void ExpectSlowestModeRate(const Loop& loop, int samples, double tolerance) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(loop.model.a);
  int slowest = 0;
  for (int i = 0; i < loop.model.a.rows(); ++i)
    if (std::abs(es.eigenvalues()[i]) > std::abs(es.eigenvalues()[slowest])) slowest = i;
  const std::complex<double> z = es.eigenvalues()[slowest];
  const Eigen::MatrixXcd left = es.eigenvectors().inverse();
  Eigen::VectorXd dx = es.eigenvectors().col(slowest).real();
  dx *= 1e-4 / dx.norm();
  const std::vector<Eigen::VectorXd> xs = Fly(loop, dx, samples);
  ASSERT_EQ(static_cast<int>(xs.size()), samples + 1) << "the flight left the small-perturbation range";
  const double fitted = FittedLogRate(xs, left.row(slowest), samples / 10);
  EXPECT_NEAR(fitted / std::log(std::abs(z)), 1.0, tolerance) << "|z| = " << std::abs(z);
}

TEST(ClosedLoopAnalysis, OneSampleMatchesTheNonlinearLoop) {
  for (const Loop& loop : {DefaultLoop(), SeedLoop("set4")}) {
    const auto size = loop.model.a.rows();
    const Eigen::VectorXd rest = Fly(loop, Eigen::VectorXd::Zero(size), 1)[1];
    EXPECT_LT(rest.norm(), 1e-12) << "the operating point is an equilibrium";
    for (Eigen::Index j = 0; j < size; ++j) {
      Eigen::VectorXd d = Eigen::VectorXd::Zero(size);
      d[j] = 1e-5;
      const Eigen::VectorXd column = (Fly(loop, d, 1)[1] - Fly(loop, -d, 1)[1]) / 2e-5;
      EXPECT_LT((column - loop.model.a.col(j)).norm(), 1e-6 * std::max(1.0, column.norm())) << loop.model.states[j];
    }
  }
}

// The embedded default's hand gains: the altitude PID (kp 4, ki 0.5, kd 4)
// on a double integrator has its slowest pole near -ki/kp = -0.125 1/s,
// lagging the integral of the altitude error; the roll/y oscillation of
// seed set 4 lives in the y and roll rates (tests above).
TEST(ClosedLoopAnalysis, ModesNameTheStateTheyLiveIn) {
  const Loop loop = DefaultLoop();
  const PointAnalysis p = AnalysePoint(loop.model, MarginDetail::kFull);
  EXPECT_EQ(p.modes.slowest.dominant_state, "int_z");
  EXPECT_NEAR(p.modes.slowest.natural_frequency_rad_s, 0.125, 0.03);
  const PointAnalysis seed = AnalysePoint(SeedLoop("set4").model, MarginDetail::kFull);
  EXPECT_TRUE(seed.modes.slowest.dominant_state == "y_rate" || seed.modes.slowest.dominant_state == "phi_rate" ||
              seed.modes.slowest.dominant_state == "eta2_rate")
      << seed.modes.slowest.dominant_state;
  EXPECT_TRUE(AnalysePoint(loop.model, MarginDetail::kNone).modes.slowest.dominant_state.empty());
}

TEST(ClosedLoopAnalysis, SlowestModeDecaysInTheNonlinearFlightAtItsRate) {
  const Loop loop = DefaultLoop();
  ASSERT_TRUE(AnalyseModes(loop.model.a, 0.02).stable);
  ExpectSlowestModeRate(loop, 600, 0.02);
}

// The seed's Routh analysis (§5.4) is of the continuous loop with the arm's
// reaction left out: with computed torque the y/roll cascade is phi = phi_d
// (kd s + kp) / (s^2 + kd s + kp) (attitude gains 10, 2) under y'' = -g phi,
// phi_d = -(kp_y e + kd_y e') / g, so s^4 + 2 s^3 + (10 + 2 kd_y) s^2 +
// (10 kd_y + 2 kp_y) s + 10 kp_y. Sets 1, 2 (kp_y = 8, kd_y = 2): Routh's
// first column has -4, roots 0.7389 +- 3.5251j; sets 3, 4 (kp_y = 2):
// -0.02546 +- 3.50289j (numpy.roots). Sampled at 0.5 ms, with an arm of
// negligible mass, the linearised loop has these roots; with the seed's arm
// (0.3 kg swinging with the roll) sets 1, 2 stay unstable and 3, 4 stable.
TEST(ClosedLoopAnalysis, ContinuousLimitMatchesTheSeedsRouthAnalysis) {
  const double ts = 5e-4;
  for (const auto& [set, real, imag] : {std::tuple{"set1", 0.73886613, 3.52507165}, std::tuple{"set2", 0.73886613, 3.52507165},
                                        std::tuple{"set3", -0.02545716, 3.50289051}, std::tuple{"set4", -0.02545716, 3.50289051}}) {
    SimulationConfig massless = toolbox::SeedCaseConfig();
    for (auto* p : {&massless.plant, &massless.nominal_model})
      for (models::ArmLink& link : p->links) link.mass_kg = 1e-7, link.inertia_diag_kgm2.setConstant(1e-12);
    const Loop loop(massless, PidGains::Named(set, 3), ts);
    const Eigen::EigenSolver<Eigen::MatrixXd> es(loop.model.a, false);
    const std::complex<double> routh(real, imag);
    std::complex<double> nearest = 1e9;
    for (int i = 0; i < loop.model.a.rows(); ++i) {
      const std::complex<double> s = std::log(es.eigenvalues()[i]) / ts;
      if (std::abs(s - routh) < std::abs(nearest - routh)) nearest = s;
    }
    EXPECT_NEAR(nearest.real(), real, 0.003) << set;
    EXPECT_NEAR(nearest.imag(), imag, 0.003) << set;
    EXPECT_EQ(AnalyseModes(SeedLoop(set, ts).model.a, ts).stable, real < 0.0) << set;
  }
}

// At the seed's own 20 ms the hold's lag takes sets 3 and 4's last damping:
// they grow slowly (|z| 1.0010 and 1.0008 per sample), sets 1 and 2 fast. The nonlinear flight grows at the predicted rate.
TEST(ClosedLoopAnalysis, SeedSetsAtTheSeedsSampleTime) {
  EXPECT_GT(AnalyseModes(SeedLoop("set1").model.a, 0.02).spectral_radius, 1.01);
  EXPECT_GT(AnalyseModes(SeedLoop("set2").model.a, 0.02).spectral_radius, 1.01);
  for (const char* set : {"set3", "set4"}) {
    const ModeSummary modes = AnalyseModes(SeedLoop(set).model.a, 0.02);
    EXPECT_FALSE(modes.stable) << set;
    EXPECT_LT(modes.spectral_radius, 1.002) << set;
  }
  ExpectSlowestModeRate(SeedLoop("set4"), 1500, 0.05);
}

// Every loop's gain margins as allmargin lists them: scaled by 0.9 x its
// upper margin k_u the loop is stable, by 1.1 x k_u unstable; scaled by
// 1.1 x its lower margin k_l stable, by 0.9 x k_l unstable. Checked in the
// linear model, and in the nonlinear flight near hover for the upper ones.
TEST(ClosedLoopAnalysis, LoopScaledByItsGainMarginsCrossesStability) {
  const Loop loop = DefaultLoop();
  const int nw = 4 + loop.config.plant.num_links();
  int upper_checked = 0, lower_checked = 0;
  for (size_t i = 0; i < loop.model.loops.size(); ++i) {
    const LoopModel& l = loop.model.loops[i];
    const LoopMargins m = ComputeMargins(l.loop);
    // Closing u = k y: A_open - k b c (L = c (zI - A_open)^-1 b).
    auto stable_at = [&](double k) { return AnalyseModes(l.loop.a - k * l.loop.b * l.loop.c, 0.02).stable; };
    if (std::isfinite(m.lower_gain_margin_db)) {
      ++lower_checked;
      const double k_l = std::pow(10.0, m.lower_gain_margin_db / 20.0);
      EXPECT_TRUE(stable_at(1.1 * k_l)) << l.name << " lower " << m.lower_gain_margin_db;
      EXPECT_FALSE(stable_at(0.9 * k_l)) << l.name << " lower " << m.lower_gain_margin_db;
    }
    if (!std::isfinite(m.upper_gain_margin_db)) continue;
    ++upper_checked;
    const double k_m = std::pow(10.0, m.upper_gain_margin_db / 20.0);
    for (const double f : {0.9, 1.1}) {
      const double k = f * k_m;
      EXPECT_EQ(stable_at(k), f < 1.0) << l.name << " x" << f;
      const Eigen::VectorXd trim = loop.linearizer.trim_w();
      const Eigen::Vector2d tilt0 = loop.linearizer.point().q.segment<2>(3);
      const Alter scale = [&](const Eigen::Vector2d& asked, Eigen::Vector2d* tilt, ControlCommand* c) {
        const int j = static_cast<int>(i);
        if (tilt && j >= nw) (*tilt)[j - nw] = tilt0[j - nw] + k * (asked[j - nw] - tilt0[j - nw]);
        if (c && j < nw) c->w[j] = trim[j] + k * (c->w[j] - trim[j]);
      };
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(l.loop.a.rows());
      dx.head(loop.config.plant.dofs()).setConstant(1e-5);
      const std::vector<Eigen::VectorXd> xs = Fly(loop, dx, 2500, scale);
      const double late = xs.back().norm(), early = xs[xs.size() / 10].norm();
      EXPECT_EQ(late < early, f < 1.0) << l.name << " x" << f << ": " << early << " -> " << late;
    }
  }
  EXPECT_GE(upper_checked, 3);
  EXPECT_GE(lower_checked, 2);
}

// Octave (Debian octave + octave-control) on sera's own exported loops: its
// freqresp, fzero and eig agree with sera's margins and spectral radius.
TEST(ClosedLoopAnalysis, MarginsAgreeWithOctave) {
  const testing::CliRun probe = testing::ProgramArgv("octave", {"--no-gui", "--norc", "-q", "--eval", "pkg load control"});
  if (probe.exit_code != 0) GTEST_SKIP() << "octave with its control package is not installed (make deps installs it)";
  const Loop loop = DefaultLoop();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sera_octave_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const double rho = AnalyseModes(loop.model.a, 0.02).spectral_radius;
  int checked = 0;
  for (const LoopModel& l : loop.model.loops) {
    const LoopMargins m = ComputeMargins(l.loop);
    if (!std::isfinite(m.crossover_rad_s) || !std::isfinite(m.phase_crossover_rad_s)) continue;
    const std::filesystem::path file = dir / (l.name + ".txt");
    toolbox::WriteStateSpaceText(l.loop, file);
    auto num = [](double v) { std::ostringstream s; s.precision(17); s << v; return s.str(); };
    const double wp_hi = std::min(m.phase_crossover_rad_s * 1.01, 3.14159265358979 / 0.02);
    const testing::CliRun r = testing::ProgramArgv(
        "octave", {"--no-gui", "--norc", "-q", SERA_SOURCE_DIR "/tests/tuning/octave/loop_check.m", file.string(),
                   num(m.crossover_rad_s * 0.99), num(m.crossover_rad_s * 1.01), num(m.phase_crossover_rad_s * 0.99),
                   num(wp_hi)});
    if (m.phase_crossover_rad_s * 1.01 > wp_hi) continue;  // at Nyquist: fzero needs a sign change
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::istringstream in(r.output);
    double wc, pm, wp, gm, octave_rho;
    ASSERT_TRUE(in >> wc >> pm >> wp >> gm >> octave_rho) << r.output;
    EXPECT_NEAR(wc, m.crossover_rad_s, 1e-6 * wc) << l.name;
    EXPECT_NEAR(pm, m.phase_margin_deg, 1e-6) << l.name;
    EXPECT_NEAR(wp, m.phase_crossover_rad_s, 1e-6 * wp) << l.name;
    EXPECT_NEAR(gm, m.gain_margin_db, 1e-6) << l.name;
    EXPECT_NEAR(octave_rho, rho, 1e-9) << l.name;
    ++checked;
  }
  std::filesystem::remove_all(dir);
  EXPECT_GE(checked, 2);
}

}  // namespace
}  // namespace sera::tuning

namespace sera::tuning {
namespace {

// The fast disk margins (from the closed loop's eigenbasis) agree with the
// broken loops' own frequency sweeps, on the default gains and on gains drawn
// at random inside the bounds (seeded).
TEST(ClosedLoopAnalysis, DiskMarginsFromTheClosedLoopAgreeWithEachLoop) {
  std::vector<Loop> loops;
  loops.push_back(DefaultLoop());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> gain(0.5, 50.0);
  for (int k = 0; k < 4; ++k) {
    Eigen::VectorXd g(27);
    for (int i = 0; i < 27; ++i) g[i] = i % 3 == 1 ? 0.0 : gain(rng);
    loops.emplace_back(toolbox::DefaultSimulationConfig(), PidGains::FromVector(g), 0.02);
  }
  for (const Loop& loop : loops) {
    const std::vector<double> fast = DiskMargins(loop.model);
    for (size_t i = 0; i < loop.model.loops.size(); ++i) {
      const double reference = ComputeMargins(loop.model.loops[i].loop).disk_margin;
      EXPECT_NEAR(fast[i], reference, 1e-6 * std::max(1.0, reference)) << loop.model.loops[i].name;
    }
  }
}

}  // namespace
}  // namespace sera::tuning
