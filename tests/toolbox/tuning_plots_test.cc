// The tune's pictures: what their scripts hand gnuplot.
#include "sera/toolbox/io/tuning_plots.h"

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "sera/toolbox/io/gnuplot.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::ReadText;
using sera::toolbox::GnuplotAvailable;
using sera::toolbox::TuningPlotInput;
using sera::toolbox::WriteTuningPlots;
using sera::tuning::SimulationResult;

// A short flight of a three-link arm: 20 samples, a little off its reference.
SimulationResult ShortFlight() {
  SimulationResult r;
  sera::tuning::Trajectory& tr = r.trajectory;
  const int samples = 20, coordinates = 9;
  tr.q = Eigen::MatrixXd::Zero(samples, coordinates);
  tr.reference = Eigen::MatrixXd::Zero(samples, coordinates);
  tr.rotor_forces = Eigen::MatrixXd::Constant(samples, 4, 5.0);
  tr.demanded_rotor_forces = tr.rotor_forces;
  for (int k = 0; k < samples; ++k) {
    tr.t.push_back(0.02 * k);
    tr.reference.row(k) << 0.1 * k, 0.0, 1.0, 0.0, 0.0, 0.0, 0.5, 0.2, 0.1;
    tr.q.row(k) = tr.reference.row(k);
    tr.q(k, 0) += 0.01 / (1 + k), tr.q(k, 2) -= 0.02 / (1 + k), tr.q(k, 6) -= 0.05 / (1 + k);
    tr.demanded_rotor_forces(k, 0) = 5.0 + 0.1 * k;
  }
  return r;
}

// A front of three rows, each meeting every hard goal or none of them.
TuningPlotInput Front(const std::filesystem::path& dir, bool meet, const SimulationResult& flight) {
  TuningPlotInput in;
  in.out_dir = dir;
  in.objective_names = {"tracking", "smoothness"};
  for (int k = 0; k < 3; ++k) {
    in.front.push_back(Eigen::Vector2d(1.0 + k, 3.0 - k));
    in.front_flies.push_back(true);
    in.front_feasible.push_back(meet);
  }
  in.point_a = 0, in.point_b = 2, in.knee = 1;
  in.responses.push_back({"knee", &flight});
  in.rotor_band = std::pair{0.0, 8.5};
  return in;
}

// A block without points is left out of the front's plot: gnuplot warns of
// an empty one each time the script runs (every row of the default front
// meets every hard goal, so it had no hollow points).
TEST(TuningPlots, AnEmptyGroupOfFrontRowsIsLeftOutOfThePlot) {
  if (!GnuplotAvailable()) GTEST_SKIP() << "gnuplot not installed";
  const SimulationResult flight = ShortFlight();
  for (const bool meet : {true, false}) {
    const std::filesystem::path dir =
        std::filesystem::path(::testing::TempDir()) / (meet ? "tuning_plots_all_meet" : "tuning_plots_none_meet");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::string why = "not set";
    ASSERT_TRUE(WriteTuningPlots(Front(dir, meet, flight), &why)) << why;
    EXPECT_EQ(why, "") << "gnuplot warned";
    const std::string gp = ReadText(dir / "pareto.gp");
    EXPECT_EQ(gp.find("$feasible using") != std::string::npos, meet) << gp;
    EXPECT_EQ(gp.find("$other using") != std::string::npos, !meet) << gp;
    EXPECT_TRUE(std::filesystem::exists(dir / "pareto.png"));
    EXPECT_TRUE(std::filesystem::exists(dir / "responses.png"));
  }
}

}  // namespace
