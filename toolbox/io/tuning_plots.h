#pragma once
// The plots of `sera tune`, drawn with gnuplot. pareto.png: the front of the
// first two objectives (a third one as the points' colour), rows that meet
// every hard goal filled, the others hollow, diverged rows not drawn; A, B,
// the knee and the manual sets with their own markers and labels.
// responses.png: for chosen gain sets, the position error |p_ref - p| over
// time, z beside its reference, each joint on an axis centred on its target
// with the reference on top, and the x-y path. The data go inline into the
// scripts, so no data file path enters them. Without gnuplot nothing is drawn
// and the reason is returned; the run goes on.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sera/tuning/closed_loop_simulator.h"

namespace sera::toolbox {

class GnuplotSession;

struct TuningPlotMark {
  std::string label;
  Eigen::VectorXd objectives;
  bool flies = true;  ///< a diverged set is listed in the key, not drawn
  bool meets_hard_goals = false;  ///< drawn filled, else hollow (as the front's points)
};

struct TuningPlotInput {
  std::filesystem::path out_dir;
  std::vector<std::string> objective_names;
  std::vector<Eigen::VectorXd> front;  ///< objectives per front row
  std::vector<bool> front_flies, front_feasible;
  int point_a = -1, point_b = -1, knee = -1;  ///< front rows; -1: none
  std::vector<TuningPlotMark> marks;          ///< manual sets
  std::vector<std::pair<std::string, const tuning::SimulationResult*>> responses;
  /// The airframe's rotor band [f_min, f_max] (N), drawn under the forces.
  std::optional<std::pair<double, double>> rotor_band;
};

/// Writes both PNGs; false (with *why) when gnuplot is missing or fails, or
/// the folder's path holds characters a gnuplot string cannot carry safely.
/// With `gnuplot`, both are drawn by that process (started earlier, see
/// GnuplotSession); else each by a gnuplot of its own.
bool WriteTuningPlots(const TuningPlotInput& input, std::string* why, GnuplotSession* gnuplot = nullptr);

/// responses.png alone (also used by `sera simulate --out`): position
/// error, altitude, joints, the demanded rotor forces against band, the path.
bool WriteResponsesPlot(const std::filesystem::path& png,
                        const std::vector<std::pair<std::string, const tuning::SimulationResult*>>& responses,
                        std::string* why, std::optional<std::pair<double, double>> band = std::nullopt,
                        GnuplotSession* gnuplot = nullptr);

}  // namespace sera::toolbox
