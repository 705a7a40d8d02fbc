// A user's own problem (Schaffer's second function, two objectives on one
// variable, Pareto set x in [1, 2] and [4, 5]) solved by sera's NSGA-II
// through the installed package. Exits 1 unless the front is right.
#include <cmath>
#include <cstdio>

#include <Eigen/Core>

#include "sera/solvers/indicators.h"
#include "sera/solvers/nsga2.h"
#include "sera/solvers/problem.h"
#include "sera/version.h"

namespace {

// Schaffer 1985, "F2": f1 piecewise linear, f2 = (x - 5)^2.
class SchafferF2 final : public sera::solvers::Problem {
 public:
  std::string Name() const override { return "schaffer_f2"; }
  int NumObjectives() const override { return 2; }
  Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(1, -5.0); }
  Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(1, 10.0); }
  bool Evaluate(sera::solvers::ConstVectorRef x, sera::solvers::VectorRef f,
                sera::solvers::VectorRef /*g*/) const override {
    const double v = x[0];
    f[0] = v <= 1 ? -v : v <= 3 ? v - 2 : v <= 4 ? 4 - v : v - 4;
    f[1] = (v - 5) * (v - 5);
    return true;
  }
};

}  // namespace

int main() {
  SchafferF2 problem;
  sera::solvers::Nsga2Options options;
  options.population_size = 40;
  options.generations = 60;
  options.seed = 7;
  sera::solvers::Summary summary = sera::solvers::Nsga2(options).Solve(problem);
  std::printf("sera %s: %s\n", sera::kVersion, summary.BriefReport().c_str());
  if (!summary.IsSolutionUsable()) return 1;
  // Every front point must lie in the Pareto set, up to a small tolerance.
  int outside = 0;
  for (const sera::solvers::Solution& s : summary.solutions) {
    const double v = s.x[0];
    if (!((v > 1 - 1e-2 && v < 2 + 1e-2) || (v > 4 - 1e-2 && v < 5 + 1e-2))) ++outside;
  }
  std::printf("front: %zu points, %d outside the Pareto set\n", summary.solutions.size(), outside);
  return outside == 0 && summary.solutions.size() >= 10 ? 0 : 1;
}
