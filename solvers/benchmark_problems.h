#pragma once
// Multi-objective test problems with known Pareto fronts: ZDT1-4, ZDT6
// (Zitzler, Deb & Thiele 2000) and DTLZ1, DTLZ2 (Deb, Thiele, Laumanns &
// Zitzler 2002/2005), each with a sampler of its true front.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "sera/solvers/problem.h"

namespace sera::solvers {

/// BenchmarkProblem is a Problem whose Pareto front is known in closed form.
/// Use it to check a multi-objective solver: compare its front with
/// SampleTrueFront() through IGD, or its hypervolume with
/// TrueFrontHypervolume().
///
///   std::unique_ptr<BenchmarkProblem> zdt1 = MakeBenchmarkProblem("zdt1");
///   Eigen::VectorXd ref = zdt1->ReferencePoint();                // (1.1, 1.1)
///   double best = zdt1->TrueFrontHypervolume(ref);               // 1.21 - 1/3
///   Eigen::MatrixXd truth = zdt1->SampleTrueFront(1000);         // 2 x 1000
class BenchmarkProblem : public Problem {
 public:
  /// About num_points points of the true Pareto front, one per column (m x K).
  /// Every returned point is on the front and non-dominated by the others;
  /// K may differ a little from num_points (lattices, disconnected fronts).
  virtual Eigen::MatrixXd SampleTrueFront(int num_points) const = 0;

  /// The reference point sera reports hypervolumes against, the usual
  /// choices: ZDT (1.1, 1.1); DTLZ2 1.1 in every objective; DTLZ1 0.55 in
  /// every objective (its front spans [0, 0.5]; 0.55 is to it what 1.1 is to
  /// a front spanning [0, 1]).
  virtual Eigen::VectorXd ReferencePoint() const = 0;

  /// Hypervolume of the whole true front against reference (dim m): in
  /// closed form where the front allows it and reference is beyond the
  /// front's nadir point, otherwise that of a dense sample (10^5 points in
  /// 2-D, about 2 10^4 in 3-D).
  virtual double TrueFrontHypervolume(const Eigen::VectorXd& reference) const;
};

/// ZDT1, ZDT2, ZDT3, ZDT4 and ZDT6 of Zitzler, Deb & Thiele 2000 (ZDT5 is
/// binary and left out), two objectives, no constraints. Default sizes as in
/// the paper: 30 variables for ZDT1-3, 10 for ZDT4 and ZDT6. Bounds [0, 1],
/// except ZDT4's x2..xn in [-5, 5]. Fronts: g = 1 and
///   ZDT1/ZDT4: f2 = 1 - sqrt(f1), f1 in [0, 1];
///   ZDT2:      f2 = 1 - f1^2,     f1 in [0, 1];
///   ZDT3:      f2 = 1 - sqrt(f1) - f1 sin(10 pi f1), its non-dominated pieces;
///   ZDT6:      f2 = 1 - f1^2,     f1 in [0.2807753191..., 1].
class Zdt final : public BenchmarkProblem {
 public:
  /// number in {1, 2, 3, 4, 6}; num_variables >= 2, or 0 for the default.
  /// Throws std::invalid_argument otherwise.
  explicit Zdt(int number, int num_variables = 0);

  std::string Name() const override;
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override;
  Eigen::MatrixXd SampleTrueFront(int num_points) const override;
  Eigen::VectorXd ReferencePoint() const override;
  double TrueFrontHypervolume(const Eigen::VectorXd& reference) const override;

  /// Smallest f1 on ZDT6's front, min over x1 of 1 - exp(-4 x1) sin^6(6 pi x1).
  static double Zdt6MinimumF1();

 private:
  int number_;
  int num_variables_;
};

/// DTLZ1 and DTLZ2 of Deb, Thiele, Laumanns & Zitzler (2005, "Scalable test
/// problems for evolutionary multiobjective optimization"), m >= 2 objectives,
/// n = m + k - 1 variables in [0, 1] (k = 5 for DTLZ1, 10 for DTLZ2 by
/// default). Fronts: DTLZ1 the simplex sum_i f_i = 0.5, f >= 0; DTLZ2 the
/// unit sphere's positive orthant sum_i f_i^2 = 1. Sampled on the simplex
/// lattice of Das & Dennis 1998 (projected onto the sphere for DTLZ2).
class Dtlz final : public BenchmarkProblem {
 public:
  /// number in {1, 2}; num_objectives >= 2; k >= 1, or 0 for the default.
  /// Throws std::invalid_argument otherwise.
  explicit Dtlz(int number, int num_objectives = 3, int k = 0);

  std::string Name() const override;
  int NumObjectives() const override { return num_objectives_; }
  Eigen::VectorXd LowerBounds() const override;
  Eigen::VectorXd UpperBounds() const override;
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override;
  Eigen::MatrixXd SampleTrueFront(int num_points) const override;
  Eigen::VectorXd ReferencePoint() const override;
  double TrueFrontHypervolume(const Eigen::VectorXd& reference) const override;

 private:
  int number_;
  int num_objectives_;
  int k_;
};

/// "zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2" (3 objectives).
std::vector<std::string> BenchmarkProblemNames();

/// Builds one of BenchmarkProblemNames() with its default sizes; throws
/// std::invalid_argument naming the allowed names otherwise.
std::unique_ptr<BenchmarkProblem> MakeBenchmarkProblem(std::string_view name);

/// The Das & Dennis 1998 simplex lattice: all points with coordinates in
/// {0, 1/H, ..., 1} summing to 1, in m dimensions (m x C(H + m - 1, m - 1)).
Eigen::MatrixXd SimplexLattice(int num_objectives, int divisions);

}  // namespace sera::solvers
