#pragma once
// EmbeddedRkIntegrator's pairs for many systems side by side ("lanes", value
// i of lane l at [i * lanes + l]): each lane integrates its own interval with
// its own step size, error control and step-size memory, in exactly the
// arithmetic of EmbeddedRkIntegrator (same operations, same order), so a
// lane's result is bit-identical to integrating that system alone whenever
// the lane system's derivative is bit-identical to the single one. The stages
// of all lanes are evaluated together, one call of the lane system per stage
// (where SIMD pays); a lane that has reached its interval's end, failed or is
// not active is masked: it rides along at step 0 and its values are ignored,
// so a diverged lane never touches the others.
//
//   EmbeddedRkLanes dp({.relative_tolerance = 1e-8}, 8, system.Dimension());
//   dp.Integrate(system, t0, t1, x, active, status);   // per-lane arrays

#include <cstdint>
#include <string>
#include <vector>

#include "sera/solvers/embedded_rk_integrator.h"

namespace sera::solvers {

/// x' = f(t, x) for Lanes() systems of one dimension, side by side.
class LaneOdeSystem {
 public:
  virtual ~LaneOdeSystem() = default;
  virtual int Dimension() const = 0;
  virtual int Lanes() const = 0;
  /// Writes f(t[l], x_l) for every lane; ok[l] = 0 where lane l's f cannot
  /// be evaluated (non-finite state or derivative), else 1.
  virtual void Derivative(const double* t, const double* x, double* x_dot, std::uint8_t* ok) = 0;
};

class EmbeddedRkLanes {
 public:
  /// Adaptive pairs only (options.fixed_steps_per_interval == 0). Throws
  /// std::invalid_argument for invalid options, lanes < 1 or dimension < 1.
  EmbeddedRkLanes(const EmbeddedRkOptions& options, int lanes, int dimension);

  /// Advances lane l from t0[l] to t1[l] (> t0[l]) in place where active[l]
  /// and writes its status[l]; other lanes are left as they are. No heap
  /// allocation.
  void Integrate(LaneOdeSystem& system, const double* t0, const double* t1, double* x, const std::uint8_t* active,
                 IntegrationStatus* status);
  /// Lane l forgets its step-size memory (a new flight in that lane).
  void Reset(int lane);

  int lanes() const { return lanes_; }
  long derivative_evaluations(int lane) const { return evaluations_[lane]; }
  /// The message of lane l's last kSolverFailed, empty otherwise.
  const std::string& last_error(int lane) const { return last_error_[lane]; }
  /// As EmbeddedRkIntegrator::Name() for the same options.
  const std::string& Name() const { return name_; }

 private:
  void Start(LaneOdeSystem& system, const double* t0, const double* t1, const double* x, const std::uint8_t* active,
             IntegrationStatus* status);
  bool ProposeSteps(const double* t0, const double* t1, IntegrationStatus* status);
  void EvaluateStage(LaneOdeSystem& system, const double* x, int s, IntegrationStatus* status);
  void ErrorEstimates(const double* x);
  void AcceptOrReject(int l, const double* t1, double* x, IntegrationStatus* status);
  void Fail(int l, IntegrationStatus why, IntegrationStatus* status);
  bool LaneFinite(const double* x, int l) const;

  EmbeddedRkOptions options_;
  const EmbeddedRkIntegrator::Tableau* tableau_;
  int lanes_, n_;
  std::string name_;
  // Per lane.
  std::vector<double> t_, h_, h_step_, h_next_, error_, coefficient_, stage_time_;
  std::vector<std::uint8_t> running_, to_end_, rejected_last_, ok_;
  std::vector<long> steps_, evaluations_;
  std::vector<std::string> last_error_;
  // Per value and lane.
  std::vector<double> k_[7], stage_;
  double exponent_;
};

}  // namespace sera::solvers
