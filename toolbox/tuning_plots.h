#pragma once
// The plots of `sera tune`, drawn with gnuplot: pareto.png (the front with
// the points A, B, the knee and the manual sets marked) and responses.png
// (link angles over time and the quadrotor's path for chosen gain sets).
// Without gnuplot nothing is drawn and the reason is returned; the run goes on.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "tuning/closed_loop_simulator.h"

namespace sera::toolbox {

struct TuningPlotInput {
  std::filesystem::path out_dir;
  Eigen::MatrixXd front;  ///< m x N objectives (G1, G2 first)
  int point_a = 0, point_b = 0, knee = 0;
  std::vector<std::pair<std::string, Eigen::VectorXd>> marks;  ///< extra labelled points (objectives)
  std::vector<std::pair<std::string, const tuning::SimulationResult*>> responses;
};

/// Writes the data files and both PNGs; false (with *why) when gnuplot is
/// missing or fails.
bool WriteTuningPlots(const TuningPlotInput& input, std::string* why);

}  // namespace sera::toolbox
