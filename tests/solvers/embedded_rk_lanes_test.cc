// The lane Runge–Kutta pairs: each lane is bit-identical to
// EmbeddedRkIntegrator on the same system (states, step-size memory across
// intervals, derivative counts, failure statuses and messages), a failing lane
// leaves the others untouched, inactive lanes are not touched at all.
#include "sera/solvers/embedded_rk_lanes.h"

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

namespace sera::solvers {
namespace {

// Van der Pol, x0' = x1, x1' = mu (1 - x0^2) x1 - x0: stiffer as mu grows;
// f fails where x0 < floor (a stand-in for a diverged plant).
struct VanDerPol {
  double mu = 1.0, floor = -std::numeric_limits<double>::infinity();
  bool operator()(const double* x, double* x_dot) const {
    x_dot[0] = x[1];
    x_dot[1] = mu * (1.0 - x[0] * x[0]) * x[1] - x[0];
    return x[0] >= floor && std::isfinite(x_dot[0]) && std::isfinite(x_dot[1]);
  }
};

class OneVanDerPol final : public OdeSystem {
 public:
  explicit OneVanDerPol(VanDerPol f) : f_(f) {}
  int Dimension() const override { return 2; }
  bool Derivative(double, const Eigen::VectorXd& x, Eigen::VectorXd& x_dot) override {
    return x.allFinite() && f_(x.data(), x_dot.data());
  }

 private:
  VanDerPol f_;
};

class VanDerPolLanes final : public LaneOdeSystem {
 public:
  explicit VanDerPolLanes(std::vector<VanDerPol> f) : f_(std::move(f)) {}
  int Dimension() const override { return 2; }
  int Lanes() const override { return static_cast<int>(f_.size()); }
  void Derivative(const double*, const double* x, double* x_dot, std::uint8_t* ok) override {
    const int L = Lanes();
    for (int l = 0; l < L; ++l) {
      double xl[2] = {x[l], x[L + l]}, dl[2] = {};
      ok[l] = std::isfinite(xl[0]) && std::isfinite(xl[1]) && f_[l](xl, dl);
      x_dot[l] = dl[0], x_dot[L + l] = dl[1];
    }
  }

 private:
  std::vector<VanDerPol> f_;
};

struct LaneRun {
  std::vector<std::vector<double>> x;  // per interval end: 2 values per lane
  std::vector<std::vector<IntegrationStatus>> status;
  std::vector<long> evaluations;
  std::vector<std::string> errors;
};

constexpr int kIntervals = 60;
constexpr double kSample = 0.02;

// Every lane from (2, 0) (or start[l]) over kIntervals samples; lane l's
// interval is shifted by l * 0.1 s (the lanes need not share times).
LaneRun FlyLanes(const std::vector<VanDerPol>& f, const EmbeddedRkOptions& o, std::vector<std::uint8_t> active,
                 const std::vector<std::array<double, 2>>& start = {}) {
  const int L = static_cast<int>(f.size());
  VanDerPolLanes system(f);
  EmbeddedRkLanes lanes(o, L, 2);
  std::vector<double> x(2 * L), t0(L), t1(L);
  for (int l = 0; l < L; ++l) x[l] = 2.0, x[L + l] = 0.0;
  for (int l = 0; l < static_cast<int>(start.size()); ++l) x[l] = start[l][0], x[L + l] = start[l][1];
  std::vector<IntegrationStatus> status(L, IntegrationStatus::kSuccess);
  LaneRun run;
  for (int k = 0; k < kIntervals; ++k) {
    for (int l = 0; l < L; ++l) t0[l] = 0.1 * l + k * kSample, t1[l] = 0.1 * l + (k + 1) * kSample;
    lanes.Integrate(system, t0.data(), t1.data(), x.data(), active.data(), status.data());
    run.x.push_back(x);
    run.status.push_back(status);
    for (int l = 0; l < L; ++l)
      if (active[l] && status[l] != IntegrationStatus::kSuccess) active[l] = 0;  // that lane's flight ends
  }
  for (int l = 0; l < L; ++l) run.evaluations.push_back(lanes.derivative_evaluations(l)), run.errors.push_back(lanes.last_error(l));
  return run;
}

// The same lane alone through EmbeddedRkIntegrator from (2, 0) (or start);
// stops at its first failure.
void ExpectLaneEqualsAlone(const LaneRun& run, int lane, int lanes, VanDerPol f, const EmbeddedRkOptions& o,
                           std::array<double, 2> start = {2.0, 0.0}) {
  OneVanDerPol system(f);
  EmbeddedRkIntegrator alone(o);
  Eigen::VectorXd x(2);
  x << start[0], start[1];
  for (int k = 0; k < kIntervals; ++k) {
    const double t0 = 0.1 * lane + k * kSample, t1 = 0.1 * lane + (k + 1) * kSample;
    const IntegrationStatus status = alone.Integrate(system, t0, t1, x);
    ASSERT_EQ(run.status[k][lane], status) << "lane " << lane << ", interval " << k;
    if (status != IntegrationStatus::kSuccess) {
      EXPECT_EQ(run.errors[lane], alone.last_error());
      break;
    }
    ASSERT_EQ(run.x[k][lane], x[0]) << "lane " << lane << ", interval " << k;
    ASSERT_EQ(run.x[k][lanes + lane], x[1]) << "lane " << lane << ", interval " << k;
  }
  EXPECT_EQ(run.evaluations[lane], alone.derivative_evaluations()) << "lane " << lane;
}

TEST(EmbeddedRkLanes, EachLaneIsBitIdenticalToIntegratingItAlone) {
  // From smooth to stiff: the lanes take different numbers of steps and
  // rejections in the same interval.
  // Eleven lanes: a vectorised block of eight and a remainder of three.
  const std::vector<VanDerPol> f = {{0.5}, {3.0}, {20.0}, {1.0}, {60.0}, {0.1},
                                    {8.0}, {2.0}, {40.0}, {5.0}, {0.7}};
  for (EmbeddedRkMethod method : {EmbeddedRkMethod::kDormandPrince54, EmbeddedRkMethod::kBogackiShampine32}) {
    const EmbeddedRkOptions o{.method = method, .relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
    const LaneRun run = FlyLanes(f, o, std::vector<std::uint8_t>(f.size(), 1));
    for (int l = 0; l < static_cast<int>(f.size()); ++l) ExpectLaneEqualsAlone(run, l, static_cast<int>(f.size()), f[l], o);
  }
}

TEST(EmbeddedRkLanes, RandomLanesWithDivergingAndNonFiniteOnesAreEachBitIdenticalToIntegratingAlone) {
  // 21 lanes (two vectorised groups of eight and a remainder of five) from
  // random states with random stiffness, so their stages drift apart; lane 4
  // starts non-finite, lanes 9 and 19 overflow to inf (their f fails), lane
  // 13's f fails below a floor, and lane 6 is not active. Every other lane
  // must be as if alone, and the others must not notice them.
  constexpr int L = 21;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mu(0.05, 50.0), state(-2.5, 2.5);
  std::vector<VanDerPol> f(L);
  std::vector<std::array<double, 2>> start(L);
  for (int l = 0; l < L; ++l) f[l].mu = mu(rng), start[l] = {state(rng), state(rng)};
  start[4][1] = std::numeric_limits<double>::quiet_NaN();
  for (int l : {9, 19}) f[l].mu = 1e3, start[l] = {1e100, 0.0};
  f[13].floor = start[13][0] - 0.05;
  std::vector<std::uint8_t> active(L, 1);
  active[6] = 0;
  for (EmbeddedRkMethod method : {EmbeddedRkMethod::kDormandPrince54, EmbeddedRkMethod::kBogackiShampine32}) {
    const EmbeddedRkOptions o{.method = method, .relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
    const LaneRun run = FlyLanes(f, o, active, start);
    EXPECT_EQ(run.status[0][4], IntegrationStatus::kNonFinite);
    for (int l : {9, 19}) EXPECT_EQ(run.status[0][l], IntegrationStatus::kDerivativeFailed) << "lane " << l;
    EXPECT_EQ(run.evaluations[6], 0);
    for (int l = 0; l < L; ++l)
      if (active[l]) ExpectLaneEqualsAlone(run, l, L, f[l], o, start[l]);
  }
}

// x' = c whatever x is (a system that never checks its state): a lane whose
// state overflows to inf within an interval while every f stays finite ends
// that interval kNonFinite, after the same steps as the scalar integrator,
// which looks at the state once, at the interval's end; the lane beside it
// is untouched.
class Drift final : public OdeSystem {
 public:
  explicit Drift(double c) : c_(c) {}
  int Dimension() const override { return 1; }
  bool Derivative(double, const Eigen::VectorXd&, Eigen::VectorXd& x_dot) override {
    x_dot[0] = c_;
    return true;
  }

 private:
  double c_;
};
class DriftLanes final : public LaneOdeSystem {
 public:
  explicit DriftLanes(std::vector<double> c) : c_(std::move(c)) {}
  int Dimension() const override { return 1; }
  int Lanes() const override { return static_cast<int>(c_.size()); }
  void Derivative(const double*, const double*, double* x_dot, std::uint8_t* ok) override {
    for (size_t l = 0; l < c_.size(); ++l) x_dot[l] = c_[l], ok[l] = 1;
  }

 private:
  std::vector<double> c_;
};

TEST(EmbeddedRkLanes, AStateThatOverflowsWithinAnIntervalEndsItNonFinite) {
  const std::vector<double> c = {1e308, 1.0};
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
  DriftLanes system(c);
  EmbeddedRkLanes lanes(o, 2, 1);
  std::vector<double> x = {1.5e308, 0.0};
  const std::vector<std::uint8_t> active = {1, 1};
  std::vector<IntegrationStatus> status(2);
  const double t0[2] = {0.0, 0.0}, t1[2] = {1.0, 1.0};
  lanes.Integrate(system, t0, t1, x.data(), active.data(), status.data());
  for (int l = 0; l < 2; ++l) {
    Drift one(c[l]);
    EmbeddedRkIntegrator alone(o);
    Eigen::VectorXd xl(1);
    xl << (l == 0 ? 1.5e308 : 0.0);
    const IntegrationStatus expected = alone.Integrate(one, 0.0, 1.0, xl);
    EXPECT_EQ(status[l], expected) << "lane " << l;
    EXPECT_EQ(lanes.derivative_evaluations(l), alone.derivative_evaluations()) << "lane " << l;
    if (expected == IntegrationStatus::kSuccess) {
      EXPECT_EQ(x[l], xl[0]);
    }
  }
  EXPECT_EQ(status[0], IntegrationStatus::kNonFinite);
  EXPECT_EQ(status[1], IntegrationStatus::kSuccess);
  EXPECT_NEAR(x[1], 1.0, 1e-12);
}

// A forced oscillator, x0' = x1, x1' = -x0 + sin(w t): f depends on t, so
// the lanes' stage times t + c_s h must be the scalar integrator's (lane l
// forced at its own frequency, its intervals shifted by 0.1 l s). The same
// system declared autonomous is handed no times at all.
struct Forced {
  double w = 1.0;
  void operator()(double t, const double* x, double* x_dot) const {
    x_dot[0] = x[1];
    x_dot[1] = -x[0] + std::sin(w * t);
  }
};
class OneForced final : public OdeSystem {
 public:
  explicit OneForced(Forced f) : f_(f) {}
  int Dimension() const override { return 2; }
  bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& x_dot) override {
    f_(t, x.data(), x_dot.data());
    return x.allFinite() && x_dot.allFinite();
  }

 private:
  Forced f_;
};
class ForcedLanes final : public LaneOdeSystem {
 public:
  ForcedLanes(std::vector<Forced> f, bool claims_autonomous) : f_(std::move(f)), claims_(claims_autonomous) {}
  int Dimension() const override { return 2; }
  int Lanes() const override { return static_cast<int>(f_.size()); }
  bool Autonomous() const override { return claims_; }
  void Derivative(const double* t, const double* x, double* x_dot, std::uint8_t* ok) override {
    const int L = Lanes();
    times_seen_ = times_seen_ || t != nullptr;
    for (int l = 0; l < L; ++l) {
      double xl[2] = {x[l], x[L + l]}, dl[2];
      f_[l](t ? t[l] : 0.0, xl, dl);
      x_dot[l] = dl[0], x_dot[L + l] = dl[1];
      ok[l] = std::isfinite(dl[0]) && std::isfinite(dl[1]) ? 1 : 0;
    }
  }
  bool times_seen() const { return times_seen_; }

 private:
  std::vector<Forced> f_;
  bool claims_, times_seen_ = false;
};

TEST(EmbeddedRkLanes, ATimeDependentSystemSeesTheScalarIntegratorsStageTimes) {
  const std::vector<Forced> f = {{1.0}, {7.0}, {30.0}, {0.3}, {12.0}};
  const int L = static_cast<int>(f.size());
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
  for (bool claims_autonomous : {false, true}) {
    ForcedLanes system(f, claims_autonomous);
    EmbeddedRkLanes lanes(o, L, 2);
    std::vector<double> x(2 * L, 0.0), t0(L), t1(L);
    const std::vector<std::uint8_t> active(L, 1);
    std::vector<IntegrationStatus> status(L);
    std::vector<OneForced> alone_systems;
    std::vector<EmbeddedRkIntegrator> alone;
    std::vector<Eigen::VectorXd> alone_x(L, Eigen::VectorXd::Zero(2));
    for (int l = 0; l < L; ++l) alone_systems.emplace_back(f[l]), alone.emplace_back(o);
    bool differs = false;  // whether t mattered: the claim of autonomy changes a result
    for (int k = 0; k < 40; ++k) {
      for (int l = 0; l < L; ++l) t0[l] = 0.1 * l + k * kSample, t1[l] = t0[l] + kSample;
      lanes.Integrate(system, t0.data(), t1.data(), x.data(), active.data(), status.data());
      for (int l = 0; l < L; ++l) {
        ASSERT_EQ(alone[l].Integrate(alone_systems[l], t0[l], t1[l], alone_x[l]), IntegrationStatus::kSuccess);
        if (claims_autonomous) {
          differs = differs || x[l] != alone_x[l][0];
          continue;
        }
        ASSERT_EQ(x[l], alone_x[l][0]) << "lane " << l << ", interval " << k;
        ASSERT_EQ(x[L + l], alone_x[l][1]) << "lane " << l << ", interval " << k;
      }
    }
    EXPECT_EQ(system.times_seen(), !claims_autonomous);
    if (claims_autonomous) {
      EXPECT_TRUE(differs);
    }
  }
}

TEST(EmbeddedRkLanes, AFailingLaneLeavesTheOthersUntouched) {
  // Lane 1's f fails once x0 falls below 1.9, within the run; lane 3 is not
  // active at all.
  std::vector<VanDerPol> f = {{2.0}, {2.0, 1.9}, {8.0}, {2.0}};
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
  const LaneRun run = FlyLanes(f, o, {1, 1, 1, 0});
  const LaneRun clean = FlyLanes({f[0], f[0], f[2], f[3]}, o, {1, 1, 1, 0});
  bool failed = false;
  for (int k = 0; k < kIntervals; ++k) {
    failed = failed || run.status[k][1] == IntegrationStatus::kDerivativeFailed;
    for (int l : {0, 2}) {
      EXPECT_EQ(run.x[k][l], clean.x[k][l]);
      EXPECT_EQ(run.x[k][4 + l], clean.x[k][4 + l]);
    }
    EXPECT_EQ(run.x[k][3], 2.0);  // inactive: never written
    EXPECT_EQ(run.x[k][7], 0.0);
  }
  EXPECT_TRUE(failed);
  ExpectLaneEqualsAlone(run, 1, 4, f[1], o);
  EXPECT_EQ(run.evaluations[3], 0);
}

TEST(EmbeddedRkLanes, TooManyStepsIsTheSolversFailureWithTheScalarMessage) {
  // Two steps per interval allowed: the stiff lane runs out, the smooth one not.
  const std::vector<VanDerPol> f = {{0.5}, {1000.0}};
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10, .max_steps_per_interval = 2};
  const LaneRun run = FlyLanes(f, o, {1, 1});
  EXPECT_EQ(run.status.back()[0], IntegrationStatus::kSuccess);
  bool failed = false;
  for (const auto& s : run.status) failed = failed || s[1] == IntegrationStatus::kSolverFailed;
  EXPECT_TRUE(failed);
  EXPECT_NE(run.errors[1].find("2 steps taken in"), std::string::npos) << run.errors[1];
  for (int l = 0; l < 2; ++l) ExpectLaneEqualsAlone(run, l, 2, f[l], o);
}

TEST(EmbeddedRkLanes, AMovedLaneCarriesOnBitForBitAndOnlyLanesUpToTheLastRunningOneAreEvaluated) {
  // One system in every lane (a lane's f must not depend on its index for a
  // move to keep it); lanes 3 and 5 start at different states, lane 5 moves
  // to lane 1 in the middle of a trial step.
  constexpr int L = 8;
  const VanDerPol f{8.0};
  VanDerPolLanes system(std::vector<VanDerPol>(L, f));
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
  EmbeddedRkLanes lanes(o, L, 2);
  const double x3[2] = {2.0, 0.0}, x5[2] = {1.5, -0.5};
  lanes.Begin(3, 0.0, 0.2, x3);
  lanes.Begin(5, 0.0, 0.5, x5);
  constexpr int kBeforeMove = 17;  // not a whole number of DP5(4) steps
  for (int t = 0; t < kBeforeMove; ++t) lanes.Tick(system);
  ASSERT_TRUE(lanes.running(5));
  EXPECT_THROW(lanes.MoveLane(5, 3), std::invalid_argument);  // lane 3 is running
  lanes.MoveLane(5, 1);
  EXPECT_FALSE(lanes.running(5));
  EXPECT_TRUE(lanes.running(1));
  long after_move = 0, lanes_evaluated_after = 0;
  while (lanes.any_running()) {
    const long before = lanes.lanes_evaluated();
    lanes.Tick(system);
    ++after_move;
    lanes_evaluated_after += lanes.lanes_evaluated() - before;
  }
  // Lanes 0..5 before the move (the last running one is 5); after it, 0..3
  // while lane 3 runs, then 0..1.
  EXPECT_EQ(lanes.lanes_evaluated() - lanes_evaluated_after, kBeforeMove * 6);
  EXPECT_LE(lanes_evaluated_after, after_move * 4);
  EXPECT_EQ(lanes.ticks(), kBeforeMove + after_move);

  OneVanDerPol one(f);
  for (auto [lane, start, end] : {std::tuple{3, x3, 0.2}, std::tuple{1, x5, 0.5}}) {
    EmbeddedRkIntegrator alone(o);
    Eigen::VectorXd x(2);
    x << start[0], start[1];
    ASSERT_EQ(alone.Integrate(one, 0.0, end, x), IntegrationStatus::kSuccess);
    EXPECT_EQ(lanes.status(lane), IntegrationStatus::kSuccess);
    EXPECT_EQ(lanes.states()[lane], x[0]) << "lane " << lane;
    EXPECT_EQ(lanes.states()[L + lane], x[1]) << "lane " << lane;
    EXPECT_EQ(lanes.derivative_evaluations(lane), alone.derivative_evaluations()) << "lane " << lane;
  }
}

// A lane that is given f(x) of each interval's start (GiveStartDerivative)
// instead of waiting for phase 0 integrates bit for bit as the scalar
// integrator, with the same derivative count, and needs fewer ticks; a lane
// past phase 0 or a non-finite f is refused and changes nothing.
TEST(EmbeddedRkLanes, AGivenStartDerivativeIsTheSystemsOwnAndSavesTheTick) {
  constexpr int L = 4, kSamples = 25;
  const std::vector<VanDerPol> f = {{0.5}, {8.0}, {2.0}, {30.0}};
  VanDerPolLanes system(f);
  const EmbeddedRkOptions o{.relative_tolerance = 1e-8, .absolute_tolerance = 1e-10};
  EmbeddedRkLanes given(o, L, 2), waited(o, L, 2);
  std::vector<Eigen::VectorXd> alone_x(L, Eigen::Vector2d(2.0, 0.0));
  std::vector<EmbeddedRkIntegrator> alone(L, EmbeddedRkIntegrator(o));
  std::vector<double> xg(2 * L), xw(2 * L);
  for (int l = 0; l < L; ++l) xg[l] = xw[l] = 2.0, xg[L + l] = xw[L + l] = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    for (int l = 0; l < L; ++l) {
      const double xl[2] = {xg[l], xg[L + l]}, xlw[2] = {xw[l], xw[L + l]};
      given.Begin(l, k * kSample, (k + 1) * kSample, xl);
      waited.Begin(l, k * kSample, (k + 1) * kSample, xlw);
      double start_f[2];
      ASSERT_TRUE(f[l](xl, start_f));
      const double not_finite[2] = {start_f[0], std::numeric_limits<double>::quiet_NaN()};
      EXPECT_FALSE(given.GiveStartDerivative(l, not_finite));
      ASSERT_TRUE(given.GiveStartDerivative(l, start_f)) << "lane " << l << ", sample " << k;
      EXPECT_FALSE(given.GiveStartDerivative(l, start_f)) << "the lane is past phase 0";
    }
    while (given.any_running()) given.Tick(system);
    while (waited.any_running()) waited.Tick(system);
    for (int l = 0; l < L; ++l) {
      OneVanDerPol one(f[l]);
      ASSERT_EQ(alone[l].Integrate(one, k * kSample, (k + 1) * kSample, alone_x[l]), IntegrationStatus::kSuccess);
      ASSERT_EQ(given.status(l), IntegrationStatus::kSuccess);
      xg[l] = given.states()[l], xg[L + l] = given.states()[L + l];
      xw[l] = waited.states()[l], xw[L + l] = waited.states()[L + l];
      ASSERT_EQ(xg[l], alone_x[l][0]) << "lane " << l << ", sample " << k;
      ASSERT_EQ(xg[L + l], alone_x[l][1]) << "lane " << l << ", sample " << k;
    }
  }
  for (int l = 0; l < L; ++l) {
    EXPECT_EQ(given.derivative_evaluations(l), alone[l].derivative_evaluations()) << "lane " << l;
    EXPECT_EQ(given.derivative_evaluations(l), waited.derivative_evaluations(l)) << "lane " << l;
  }
  EXPECT_EQ(given.start_derivatives_given(), L * kSamples);
  EXPECT_EQ(waited.start_derivatives_given(), 0);
  EXPECT_EQ(given.phase0_ticks(), 0);
  EXPECT_EQ(waited.phase0_ticks(), kSamples);  // all lanes start together here
  EXPECT_EQ(given.ticks(), waited.ticks() - kSamples);
  EXPECT_EQ(given.lanes_running() + given.start_derivatives_given(), waited.lanes_running());
}

TEST(EmbeddedRkLanes, RejectsFixedStepsAndBadSizes) {
  EXPECT_THROW(EmbeddedRkLanes({.fixed_steps_per_interval = 4}, 4, 2), std::invalid_argument);
  EXPECT_THROW(EmbeddedRkLanes({}, 0, 2), std::invalid_argument);
  EXPECT_THROW(EmbeddedRkLanes({}, 4, 0), std::invalid_argument);
  EXPECT_EQ(EmbeddedRkLanes({.relative_tolerance = 1e-8}, 4, 2).Name(),
            EmbeddedRkIntegrator({.relative_tolerance = 1e-8}).Name());
}

}  // namespace
}  // namespace sera::solvers
