#pragma once
// `sera simulate` as a library job: the configuration a flight uses (a
// config file or the embedded default, a gain set, or a row of a tune
// folder's pareto.csv or of a study case's front.csv, flown on that folder's
// own config.yaml), the flight and its goals, then trajectory.csv,
// metrics.json and responses.png.
//
//   FlightRequest request;
//   request.run_dir = "runs/tune-1";
//   request.row = "knee";
//   const Flight flight = ResolveFlight(request, std::cerr);
//   const FlightResult r = FlyFlight(flight);
//   std::filesystem::create_directories("runs/knee");  // WriteFlight writes into it
//   std::string why;
//   if (!WriteFlight(flight, r, "runs/knee", &why)) std::cerr << "plot skipped: " << why << "\n";

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sera/toolbox/config/simulation_config.h"
#include "sera/toolbox/io/front_table.h"
#include "sera/tuning/closed_loop_simulator.h"

namespace sera::toolbox {

/// What the user asked to fly (the options of `sera simulate`).
struct FlightRequest {
  std::string config_path;          ///< empty: the embedded default
  std::string gains;                ///< a set name or a gains CSV; empty: the config's
  std::string run_dir;              ///< a sera tune folder or a study's case folder; excludes config_path and gains
  /// Row of `gains`, of run_dir's pareto.csv (a case: its front.csv), or knee / A / B.
  std::optional<std::string> row;
  int plant = 0;                    ///< which of the config's tuning.plants
  std::optional<double> link_length_m, link_mass_kg, payload_kg;
  std::string integrator;           ///< empty: the config's
  bool accept_modified = false;     ///< fly a run folder whose files changed since tune wrote them
  bool strict = false;              ///< refuse inertias that break the triangle inequality
};

/// The resolved flight: its configuration, and where it comes from a tune
/// or case folder, that folder's front and the row flown.
struct Flight {
  SimulationConfig config;
  std::optional<FrontTable> front;
  int row = 0;
  bool from_run = false;
  int plants = 1;  ///< the configuration's tuning.plants (1 when it lists none)
  int plant = 0;   ///< the one flown
};

/// One goal of the configuration on the flight.
struct FlightGoal {
  std::string name;
  std::optional<double> value;   ///< unset when the flight diverged (v <= 1: met)
  std::optional<double> stored;  ///< the front row's stored value, when flown from a tune folder
  bool hard = false;
};

struct FlightResult {
  tuning::SimulationResult result;
  std::string controller_name;
  /// Set for the cascaded PID: its goals; goals_error says why they were not scored.
  std::vector<FlightGoal> goals;
  bool goals_scored = false;
  std::string goals_error;
  /// On an idealised plant: the demanded rotor forces outside [0, f_max], in words; else empty.
  std::string rotor_violation;
};

/// Resolves the request; throws std::invalid_argument naming the option.
/// Warnings (modified run folder, inertias) go to `warnings`.
Flight ResolveFlight(const FlightRequest& request, std::ostream& warnings);

/// Flies it and scores its goals; writes nothing.
FlightResult FlyFlight(const Flight& flight);

/// trajectory.csv, metrics.json and responses.png in `out_dir`, a folder
/// that exists (`sera simulate` claims it first: run_folder.h); returns
/// whether the plot was drawn, and why not in `why`.
bool WriteFlight(const Flight& flight, const FlightResult& result, const std::filesystem::path& out_dir,
                 std::string* why);

}  // namespace sera::toolbox
