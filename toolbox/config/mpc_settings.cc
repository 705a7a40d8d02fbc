#include "sera/toolbox/config/mpc_settings.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "sera/models/angles.h"
#include "sera/toolbox/config/tuning_settings.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/yaml_fields.h"

namespace sera::toolbox {
namespace {

using F = YamlFields;

// The unit of each weight, in MpcWeightNames order (for the errors).
const char* const kMpcWeightUnits[] = {"m^-2", "rad^-2", "rad^-2", "rad^-2", "(m/s)^-2", "(rad/s)^-2",
                                       "N^-2", "(N m)^-2"};

// A number in [min, max] (max: +inf for none), or > min when `open`.
double MpcNumber(const YAML::Node& node, const std::string& field, double min, double max, bool open,
                 const std::string& unit) {
  const double v = F::Number(node, field);
  const bool low_ok = open ? v > min : v >= min;
  if (!low_ok || v > max) {
    const std::string range = std::string(open ? "> " : ">= ") + FormatDouble(min) +
                              (std::isfinite(max) ? " and <= " + FormatDouble(max) : "");
    throw std::invalid_argument(field + ": expected " + range + (unit.empty() ? "" : " (" + unit + ")") + ", got " +
                                FormatDouble(v) + F::Where(node));
  }
  return v;
}

// The shortest decimal v with v / 1000 == seconds exactly, so that a written
// max_solve_ms reads back bit for bit.
std::string ExactMilliseconds(double seconds) {
  for (int precision = 1; precision <= 17; ++precision) {
    char b[40];
    std::snprintf(b, sizeof b, "%.*g", precision, seconds * 1e3);
    if (std::strtod(b, nullptr) / 1e3 == seconds) return b;
  }
  double up = seconds * 1e3, down = up;
  for (int step = 0; step < 8; ++step) {
    up = std::nextafter(up, INFINITY);
    down = std::nextafter(down, -INFINITY);
    if (up / 1e3 == seconds) return FormatDouble(up);
    if (down / 1e3 == seconds) return FormatDouble(down);
  }
  return FormatDouble(seconds * 1e3);
}

void ParseMpcWeights(const YAML::Node& node, tuning::MpcWeights& weights) {
  const std::string p = "mpc.weights";
  F::CheckKeys(node, p, {"position", "tilt", "yaw", "joint", "velocity", "rate", "rotor_force_change",
                         "joint_torque_change"});
  Eigen::VectorXd w = tuning::MpcWeightsVector(weights);
  const auto& names = tuning::MpcWeightNames();
  for (size_t i = 0; i < names.size(); ++i) {
    const YAML::Node value = node[names[i]];
    if (!value) continue;
    // Input-change weights must be > 0: they keep the QP strictly convex.
    w[static_cast<Eigen::Index>(i)] =
        MpcNumber(value, p + "." + names[i], 0.0, INFINITY, /*open=*/i >= 6, kMpcWeightUnits[i]);
  }
  weights = tuning::MpcWeightsFromVector(w);
}

}  // namespace

void ParseMpcSettings(const YAML::Node& node, MpcSettings& s) {
  const std::string p = "mpc";
  F::CheckKeys(node, p, {"prediction_horizon", "control_horizon", "weights", "terminal_cost", "joint_torque_limit_nm",
                         "offset_free", "disturbance_time_constant_s", "relinearise_deg", "max_solve_ms",
                         "qp_max_iterations", "tune", "tune_decades"});
  tuning::MpcOptions& o = s.options;
  if (node["prediction_horizon"])
    o.prediction_horizon = static_cast<int>(F::Integer(node["prediction_horizon"], p + ".prediction_horizon", 1, 200));
  if (node["control_horizon"])
    o.control_horizon = static_cast<int>(F::Integer(node["control_horizon"], p + ".control_horizon", 1, 200));
  if (o.control_horizon > o.prediction_horizon)
    throw std::invalid_argument(p + ".control_horizon: expected 1 <= control_horizon <= prediction_horizon (" +
                                std::to_string(o.prediction_horizon) + "), got " + std::to_string(o.control_horizon) +
                                F::Where(node["control_horizon"] ? node["control_horizon"] : node));
  if (node["weights"]) ParseMpcWeights(node["weights"], o.weights);
  if (node["terminal_cost"]) o.terminal_cost = F::Boolean(node["terminal_cost"], p + ".terminal_cost");
  if (node["joint_torque_limit_nm"])
    o.joint_torque_limit_nm = MpcNumber(node["joint_torque_limit_nm"], p + ".joint_torque_limit_nm", 0.0, INFINITY,
                                        true, "N m");
  if (node["offset_free"]) o.offset_free = F::Boolean(node["offset_free"], p + ".offset_free");
  if (node["disturbance_time_constant_s"])
    o.disturbance_time_constant_s = MpcNumber(node["disturbance_time_constant_s"], p + ".disturbance_time_constant_s",
                                              0.0, 100.0, false, "s");
  if (node["relinearise_deg"])
    o.relinearise_rad = models::kDeg * MpcNumber(node["relinearise_deg"], p + ".relinearise_deg", 0.0, 180.0, false, "deg");
  if (node["max_solve_ms"])
    o.max_solve_s = MpcNumber(node["max_solve_ms"], p + ".max_solve_ms", 0.0, 1e6, false, "ms, 0: no cap") / 1e3;
  if (node["qp_max_iterations"])
    o.qp.max_iterations = static_cast<int>(F::Integer(node["qp_max_iterations"], p + ".qp_max_iterations", 1, 10000));
  if (node["tune"]) s.tune = F::Boolean(node["tune"], p + ".tune");
  if (node["tune_decades"]) s.tune_decades = MpcNumber(node["tune_decades"], p + ".tune_decades", 0.0, 6.0, true, "");
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument(why + F::Where(node));
}

YAML::Node MpcSettingsYaml(const MpcSettings& s) {
  const tuning::MpcOptions& o = s.options;
  YAML::Node node;
  node["prediction_horizon"] = o.prediction_horizon;
  node["control_horizon"] = o.control_horizon;
  const Eigen::VectorXd w = tuning::MpcWeightsVector(o.weights);
  const auto& names = tuning::MpcWeightNames();
  for (size_t i = 0; i < names.size(); ++i) node["weights"][names[i]] = FormatDouble(w[static_cast<Eigen::Index>(i)]);
  node["terminal_cost"] = o.terminal_cost;
  node["joint_torque_limit_nm"] = FormatDouble(o.joint_torque_limit_nm);
  node["offset_free"] = o.offset_free;
  node["disturbance_time_constant_s"] = FormatDouble(o.disturbance_time_constant_s);
  node["relinearise_deg"] = ExactDegrees(o.relinearise_rad);
  node["max_solve_ms"] = ExactMilliseconds(o.max_solve_s);
  node["qp_max_iterations"] = o.qp.max_iterations;
  node["tune"] = s.tune;
  node["tune_decades"] = FormatDouble(s.tune_decades);
  return node;
}

}  // namespace sera::toolbox
