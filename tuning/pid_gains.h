#pragma once
// The gains of the parallel PID loops (5.24): one [Kp, Ki, Kd] triple per
// controlled variable x, y, z, phi, theta, psi, eta_1 ... eta_n, in that order
// (27 gains for the seed's 3-link arm, the decision vector of (5.25)).
//
//   PidGains gains = PidGains::Named("set4", 3);
//   Eigen::VectorXd v = gains.ToVector();          // kp_x, ki_x, kd_x, kp_y, ...
//   PidGains back = PidGains::FromVector(v);

#include <string>
#include <vector>

#include <Eigen/Core>

namespace sera::tuning {

struct PidTriple {
  double kp = 0.0;
  double ki = 0.0;
  double kd = 0.0;
};

class PidGains {
 public:
  PidGains() = default;
  explicit PidGains(std::vector<PidTriple> triples) : triples_(std::move(triples)) {}

  /// Variable names x, y, z, phi, theta, psi, eta1 ... etan.
  static std::vector<std::string> VariableNames(int num_links);
  /// Gain names kp_x, ki_x, kd_x, ..., kd_etan (the CSV header).
  static std::vector<std::string> GainNames(int num_links);
  /// Built-in sets: set1..set4 (manual, seed Table 5.3) and set5, set6 (the
  /// seed's own NSGA-II results, Table 5.5). The seed's sets give every joint
  /// the same gains; that triple is repeated for arms of other lengths.
  /// Throws std::invalid_argument for an unknown name.
  static PidGains Named(const std::string& name, int num_links);
  static std::vector<std::string> BuiltInNames();

  /// 3 (6 + n) gains in GainNames order.
  Eigen::VectorXd ToVector() const;
  /// Throws std::invalid_argument unless the size is a multiple of 3 >= 21.
  static PidGains FromVector(const Eigen::VectorXd& gains);

  int num_variables() const { return static_cast<int>(triples_.size()); }
  int num_links() const { return num_variables() - 6; }
  const PidTriple& operator[](int variable) const { return triples_[variable]; }
  PidTriple& operator[](int variable) { return triples_[variable]; }
  /// Throws std::invalid_argument naming the first negative or non-finite gain.
  void Validate() const;

 private:
  std::vector<PidTriple> triples_;
};

}  // namespace sera::tuning
