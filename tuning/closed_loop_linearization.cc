#include "sera/tuning/closed_loop_linearization.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sera/tuning/linearized_model.h"

namespace sera::tuning {
namespace {

// The gains' variable names in PidGains order.
std::vector<std::string> VariableNames(int num_links) {
  std::vector<std::string> v = {"x", "y", "z", "phi", "theta", "psi"};
  for (int i = 1; i <= num_links; ++i) v.push_back("eta" + std::to_string(i));
  return v;
}

std::vector<std::string> InputNames(int num_links) {
  std::vector<std::string> v = {"f_z", "mu_x", "mu_y", "mu_z"};
  for (int i = 1; i <= num_links; ++i) v.push_back("tau_" + std::to_string(i));
  return v;
}

// The tilt the position loop asks for at q, qd with zero integrals (no
// gain acts at zero error, so any gains give it).
Eigen::Vector2d AskedTilt(const models::AerialManipulatorParameters& nominal, const CascadedPidOptions& options,
                          const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const ReferenceSample& reference,
                          double sample_time_s) {
  const int dofs = nominal.dofs();
  CascadedPidController pid(PidGains::FromVector(Eigen::VectorXd::Zero(3 * dofs)), nominal, options);
  pid.SetLinearState(Eigen::VectorXd::Zero(dofs + 2));
  ControlCommand command;
  return pid.UpdateWithTilt({1, 0.0, sample_time_s, q, qd, reference}, Eigen::Vector2d::Zero(), &command);
}

LinearizationPoint MakePoint(const Scenario& scenario, const models::AerialManipulatorParameters& nominal,
                             const CascadedPidOptions& options, double t, bool at_rest, const std::string& name) {
  const int n = nominal.num_links(), dofs = nominal.dofs();
  LinearizationPoint p;
  p.name = name;
  p.t_s = t;
  p.reference = scenario.Sample(t);
  ReferenceSample& r = p.reference;
  if (at_rest) {
    r.velocity.setZero();
    r.acceleration.setZero();
    r.yaw_rate = 0.0;
    r.joint_rates.setZero();
  }
  p.q = Eigen::VectorXd::Zero(dofs);
  p.qd = Eigen::VectorXd::Zero(dofs);
  p.q.head<3>() = r.position;
  p.q[5] = r.yaw;
  p.q.tail(n) = r.joints;
  p.qd.head<3>() = r.velocity;
  p.qd[5] = r.yaw_rate;
  p.qd.tail(n) = r.joint_rates;
  p.q.segment<2>(3) = AskedTilt(nominal, options, p.q, p.qd, r, scenario.sample_time_s);
  return p;
}

}  // namespace

std::vector<std::string> LoopNames(int num_links) {
  std::vector<std::string> v = InputNames(num_links);
  v.push_back("phi_d");
  v.push_back("theta_d");
  return v;
}

LinearizationPoint HoverPoint(const Scenario& scenario, const models::AerialManipulatorParameters& nominal,
                              const CascadedPidOptions& options) {
  return MakePoint(scenario, nominal, options, scenario.duration_s, true, "hover");
}

LinearizationPoint PathPoint(const Scenario& scenario, const models::AerialManipulatorParameters& nominal,
                             const CascadedPidOptions& options, double t_s, const std::string& name) {
  return MakePoint(scenario, nominal, options, t_s, false, name);
}

std::vector<LinearizationPoint> AnalysisPoints(const Scenario& scenario,
                                               const models::AerialManipulatorParameters& nominal,
                                               const CascadedPidOptions& options) {
  std::vector<LinearizationPoint> points = {HoverPoint(scenario, nominal, options)};
  const double start = scenario.approach_s, span = scenario.duration_s - scenario.approach_s;
  for (int percent : {25, 50, 75})
    points.push_back(PathPoint(scenario, nominal, options, start + span * percent / 100.0,
                               "path_" + std::to_string(percent)));
  return points;
}

struct ClosedLoopLinearizer::ControllerJacobian {
  // w = w_x x + w_z z + w_v v, z+ = z_x x + z_z z + z_v v, y = y_x x + y_z z
  // (v: the tilt the attitude loop follows; y: the tilt the position loop asks for).
  Eigen::MatrixXd w_x, w_z, w_v, z_x, z_z, z_v, y_x, y_z;
};

ClosedLoopLinearizer::ClosedLoopLinearizer(const models::AerialManipulatorParameters& plant,
                                           const PlantOptions& plant_options,
                                           const models::AerialManipulatorParameters& nominal,
                                           const CascadedPidOptions& controller_options, LinearizationPoint point,
                                           double sample_time_s)
    : nominal_(nominal), controller_options_(controller_options), point_(std::move(point)), sample_time_s_(sample_time_s) {
  if (plant_options.actuator_lag.enabled())
    throw std::invalid_argument("linear analysis: plant.actuator_lag is not in the linear model; set its time constants to 0");
  if (plant.num_links() != nominal.num_links())
    throw std::invalid_argument("linear analysis: the plant and the controller's model have different link counts");
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("linear analysis: sample time must be > 0");
  const int dofs = nominal.dofs(), nw = 4 + nominal.num_links();

  // The trim: the loop's output at zero error, its tilt references steady.
  CascadedPidController pid(PidGains::FromVector(Eigen::VectorXd::Zero(3 * dofs)), nominal, controller_options);
  Eigen::VectorXd z0 = Eigen::VectorXd::Zero(dofs + 2);
  z0.tail<2>() = point_.q.segment<2>(3);
  pid.SetLinearState(z0);
  ControlCommand command;
  pid.UpdateWithTilt({1, point_.t_s, sample_time_s, point_.q, point_.qd, point_.reference}, z0.tail<2>(), &command);
  trim_w_ = command.w;
  trim_saturated_ = command.saturated;

  const LinearizedModel model(plant);
  Eigen::VectorXd x0(2 * dofs);
  x0 << point_.q, point_.qd;
  const Eigen::VectorXd u0 = model.WrenchToInputs(trim_w_);
  if (plant_options.rotor_limits.enabled) {
    const models::RotorBand band = AirframeRotorBand(plant, plant_options);
    for (int r = 0; r < 4; ++r)
      if (u0[r] < band.min_n || u0[r] > band.max_n) trim_saturated_ = true;  // the plant clips there
  }
  const DiscreteAffineModel d = model.Discretise(x0, u0, sample_time_s);
  // w -> u is linear (5.18 inverted for the rotors, identity for the joints).
  Eigen::MatrixXd to_inputs(nw, nw);
  for (int j = 0; j < nw; ++j) to_inputs.col(j) = model.WrenchToInputs(Eigen::VectorXd::Unit(nw, j));
  plant_a_ = d.a;
  plant_b_ = d.b * to_inputs;
}

ClosedLoopLinearizer::ControllerJacobian ClosedLoopLinearizer::Differentiate(const PidGains& gains) const {
  const int dofs = nominal_.dofs(), nx = 2 * dofs, nz = dofs + 2, nw = 4 + nominal_.num_links();
  CascadedPidController pid(gains, nominal_, controller_options_);
  const Eigen::Vector2d tilt0 = point_.q.segment<2>(3);
  Eigen::VectorXd xi0(nx + nz + 2);  // [x, z, v]
  xi0 << point_.q, point_.qd, Eigen::VectorXd::Zero(dofs), tilt0, tilt0;
  // The sample map (x, z, v) -> (w, z+, y) of the controller itself.
  auto map = [&](const Eigen::VectorXd& xi) {
    const Eigen::VectorXd q = xi.head(dofs), qd = xi.segment(dofs, dofs);
    pid.SetLinearState(xi.segment(nx, nz));
    ControlCommand command;
    const Eigen::Vector2d y =
        pid.UpdateWithTilt({1, point_.t_s, sample_time_s_, q, qd, point_.reference}, xi.tail<2>(), &command);
    Eigen::VectorXd out(nw + nz + 2);
    out << command.w, pid.LinearState(), y;
    return out;
  };
  Eigen::MatrixXd jac(nw + nz + 2, nx + nz + 2);
  for (int j = 0; j < xi0.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(xi0[j]));
    Eigen::VectorXd plus = xi0, minus = xi0;
    plus[j] += h;
    minus[j] -= h;
    jac.col(j) = (map(plus) - map(minus)) / (2.0 * h);
  }
  ControllerJacobian c;
  c.w_x = jac.block(0, 0, nw, nx), c.w_z = jac.block(0, nx, nw, nz), c.w_v = jac.block(0, nx + nz, nw, 2);
  c.z_x = jac.block(nw, 0, nz, nx), c.z_z = jac.block(nw, nx, nz, nz), c.z_v = jac.block(nw, nx + nz, nz, 2);
  c.y_x = jac.block(nw + nz, 0, 2, nx), c.y_z = jac.block(nw + nz, nx, 2, nz);
  return c;
}

ClosedLoopModel ClosedLoopLinearizer::Linearize(const PidGains& gains) const {
  const int n = nominal_.num_links(), dofs = nominal_.dofs(), nx = 2 * dofs, nw = 4 + n;
  const ControllerJacobian j = Differentiate(gains);

  // Keep the integrals with a gain, and the previous tilt references.
  const std::vector<std::string> variables = VariableNames(n);
  std::vector<int> kept;
  std::vector<std::string> states;
  for (const std::string& v : variables) states.push_back(v);
  for (const std::string& v : variables) states.push_back(v + "_rate");
  for (int i = 0; i < dofs; ++i)
    if (gains[i].ki != 0.0) kept.push_back(i), states.push_back("int_" + variables[i]);
  kept.push_back(dofs), states.push_back("phi_d_prev");
  kept.push_back(dofs + 1), states.push_back("theta_d_prev");
  const int nz = static_cast<int>(kept.size()), size = nx + nz;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(nz, dofs + 2);  // z_kept = s z
  for (int k = 0; k < nz; ++k) s(k, kept[k]) = 1.0;

  // The controller's maps over X = [x, z_kept], with the tilt loop open (v
  // an input) and closed (v = y).
  auto over_x = [&](const Eigen::MatrixXd& of_x, const Eigen::MatrixXd& of_z) {
    Eigen::MatrixXd m(of_x.rows(), size);
    m << of_x, of_z * s.transpose();
    return m;
  };
  const Eigen::MatrixXd w_open = over_x(j.w_x, j.w_z), z_open = s * over_x(j.z_x, j.z_z);
  const Eigen::MatrixXd y = over_x(j.y_x, j.y_z), w_v = j.w_v, z_v = s * j.z_v;
  const Eigen::MatrixXd w_closed = w_open + w_v * y, z_closed = z_open + z_v * y;
  auto assemble = [&](const Eigen::MatrixXd& w, const Eigen::MatrixXd& z) {
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(size, size);
    a.topLeftCorner(nx, nx) = plant_a_;
    a.topRows(nx) += plant_b_ * w;
    a.bottomRows(nz) = z;
    return a;
  };

  ClosedLoopModel m;
  m.point = point_.name;
  m.sample_time_s = sample_time_s_;
  m.a = assemble(w_closed, z_closed);
  m.states = states;
  m.controller_states = kept;
  m.trim_saturated = trim_saturated_;
  const std::vector<std::string> inputs = InputNames(n);
  for (int i = 0; i < nw; ++i) {  // broken at actuator input i
    Eigen::MatrixXd w = w_closed;
    w.row(i).setZero();
    DiscreteSiso loop{assemble(w, z_closed), Eigen::VectorXd::Zero(size), -w_closed.row(i), 0.0, sample_time_s_};
    loop.b.head(nx) = plant_b_.col(i);
    m.loops.push_back({inputs[i], std::move(loop)});
  }
  const char* tilt_names[2] = {"phi_d", "theta_d"};
  for (int c = 0; c < 2; ++c) {  // broken at tilt command c, the other closed
    const int o = 1 - c;
    const Eigen::MatrixXd w = w_open + w_v.col(o) * y.row(o), z = z_open + z_v.col(o) * y.row(o);
    DiscreteSiso loop{assemble(w, z), Eigen::VectorXd::Zero(size), -y.row(c), 0.0, sample_time_s_};
    loop.b.head(nx) = plant_b_ * w_v.col(c);
    loop.b.tail(nz) = z_v.col(c);
    m.loops.push_back({tilt_names[c], std::move(loop)});
  }
  return m;
}

}  // namespace sera::tuning
