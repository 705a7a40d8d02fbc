#pragma once
// A discrete-time controller for the aerial manipulator: at each sample time
// t_k it maps the measured state and the references to the inputs
// w = [f_z, mu_phi, mu_theta, mu_psi, tau_1 ... tau_n] held on [t_k, t_k+1).
// It owns its internal state (integrators, previous references); the
// simulator owns time and passes the sample time T_s with every sample.
//
//   CascadedPidController pid(PidGains::Named("set4", 3), nominal, {});
//   pid.Reset();
//   ControlCommand u = pid.Update({k, t, 0.02, q, qd, reference});

#include <memory>
#include <string>

#include <Eigen/Core>

#include "sera/tuning/scenario.h"

namespace sera::tuning {

struct ControllerInput {
  int k = 0;                     ///< sample index
  double t = 0.0;                ///< t_k (s)
  double sample_time_s = 0.0;    ///< T_s = t_k+1 - t_k (s), owned by the simulator
  const Eigen::VectorXd& q;      ///< measured coordinates (6 + n)
  const Eigen::VectorXd& qd;     ///< measured rates (6 + n)
  const ReferenceSample& reference;
};

struct ControlCommand {
  Eigen::VectorXd w;  ///< 4 + n inputs (N, N m)
  /// Attitude references the loop used (rad): the cascade's phi_d, theta_d and
  /// the scenario's psi_d; G1 measures roll and pitch against them.
  Eigen::Vector3d attitude_reference = Eigen::Vector3d::Zero();
  /// Set by a controller that allocates its wrench to rotor forces: the rotor
  /// forces its control law demanded before allocation (N), and whether the
  /// allocation had to give something up. w then holds the allocated wrench.
  bool demand_known = false;
  Eigen::Vector4d demanded_rotor_forces = Eigen::Vector4d::Zero();
  bool saturated = false;
};

class Controller {
 public:
  virtual ~Controller() = default;
  /// Clears the internal state before a run.
  virtual void Reset() = 0;
  virtual ControlCommand Update(const ControllerInput& input) = 0;
  /// Same as Update, writing into *command, whose w keeps its storage: the
  /// simulator calls this once per sample, so a controller that overrides it
  /// keeps the hot path free of heap allocation. The default calls Update.
  virtual void UpdateInto(const ControllerInput& input, ControlCommand* command) {
    *command = Update(input);
  }
  virtual std::string Name() const = 0;
};

/// w = 0 at every sample: free flight and fall.
class ZeroInputController final : public Controller {
 public:
  explicit ZeroInputController(int num_links) : num_links_(num_links) {}
  void Reset() override {}
  ControlCommand Update(const ControllerInput& input) override;
  std::string Name() const override { return "none"; }

 private:
  int num_links_;
};

}  // namespace sera::tuning
