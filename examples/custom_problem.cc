// A user-defined constrained problem solved with NSGA-II: the Binh & Korn
// (1997) problem BNH, two objectives and two inequality constraints.
//
//   min f1 = 4 x1^2 + 4 x2^2,  f2 = (x1 - 5)^2 + (x2 - 5)^2
//   s.t. (x1 - 5)^2 + x2^2 <= 25,  (x1 - 8)^2 + (x2 + 3)^2 >= 7.7,
//        0 <= x1 <= 5, 0 <= x2 <= 3.
//
// Run: build/release/examples/example_custom_problem

#include <cstdio>

#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"

namespace {

using sera::solvers::ConstVectorRef;
using sera::solvers::VectorRef;

// The whole problem definition: sizes, bounds, one evaluation.
class BinhKorn final : public sera::solvers::Problem {
 public:
  std::string Name() const override { return "bnh"; }
  int NumObjectives() const override { return 2; }
  int NumInequalityConstraints() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::Vector2d(0.0, 0.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::Vector2d(5.0, 3.0); }
  bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const override {
    f[0] = 4.0 * x[0] * x[0] + 4.0 * x[1] * x[1];
    f[1] = (x[0] - 5.0) * (x[0] - 5.0) + (x[1] - 5.0) * (x[1] - 5.0);
    g[0] = (x[0] - 5.0) * (x[0] - 5.0) + x[1] * x[1] - 25.0;          // <= 0
    g[1] = 7.7 - (x[0] - 8.0) * (x[0] - 8.0) - (x[1] + 3.0) * (x[1] + 3.0);  // <= 0
    return true;
  }
};

}  // namespace

int main() {
  const BinhKorn problem;
  sera::solvers::Nsga2Options options;  // Table 5.2 defaults: population 60, 50 generations
  options.population_size = 100;
  options.generations = 100;
  options.num_threads = 2;
  options.hypervolume_reference = Eigen::Vector2d(140.0, 50.0);
  const sera::solvers::Summary summary = sera::solvers::Nsga2(options).Solve(problem);
  std::printf("%s\n", summary.BriefReport().c_str());
  if (!summary.IsSolutionUsable()) return 1;

  Eigen::MatrixXd front(2, static_cast<Eigen::Index>(summary.solutions.size()));
  for (std::size_t k = 0; k < summary.solutions.size(); ++k) front.col(k) = summary.solutions[k].f;
  const auto& knee = summary.solutions[sera::solvers::KneePointIndex(front)];
  std::printf("hypervolume %.4f against (140, 50)\n", summary.history.back().hypervolume);
  std::printf("knee: x = (%.4f, %.4f), f = (%.4f, %.4f)\n", knee.x[0], knee.x[1], knee.f[0], knee.f[1]);
  return 0;
}
