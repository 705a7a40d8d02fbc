#include "sera/solvers/gradient_problem.h"
#include "sera/solvers/thread_count.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace sera::solvers {
namespace {

// One finite-difference formula for variable i: derivative =
// sum_k coefficient_k * value(column_k) / h, where column -1 is x itself.
struct Formula {
  std::vector<int> columns;
  std::vector<double> coefficients;
  double h = 0.0;
};

// The largest power of two <= value (value > 0): stencil offsets that are
// powers of two keep x + h - x == h in floating point.
double PowerOfTwoAtMost(double value) {
  int exponent = 0;
  std::frexp(value, &exponent);  // value = m 2^exponent, m in [0.5, 1)
  return std::ldexp(1.0, exponent - 1);
}

double PowerOfTwoNear(double value) {
  return std::ldexp(1.0, static_cast<int>(std::lround(std::log2(value))));
}

}  // namespace

bool FiniteDifferenceOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (!(relative_step > 0.0 && relative_step <= 0.1)) {
    out << "finite_difference.relative_step: expected a value in (0, 0.1], got " << relative_step;
  } else if (!ValidThreadCount(num_threads)) {
    out << "finite_difference.num_threads: expected a value in [0, " << kMaxThreads << "] (0 = OpenMP's default), got "
        << num_threads;
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

std::int64_t StencilEvaluations(int num_variables, DifferenceScheme scheme) {
  return static_cast<std::int64_t>(num_variables) * (scheme == DifferenceScheme::kCentral ? 2 : 4);
}

GradientEvaluation CentralDifferences(const Problem& problem, const Eigen::VectorXd& x,
                                      const FiniteDifferenceOptions& options,
                                      const PointEvaluation* known_value) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  const int n = static_cast<int>(lower.size());
  const int m = problem.NumObjectives();
  const int p = problem.NumInequalityConstraints();
  if (x.size() != n) {
    throw std::invalid_argument("CentralDifferences: expected x of dim " + std::to_string(n) +
                                ", got " + std::to_string(x.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!(x[i] >= lower[i] && x[i] <= upper[i])) {
      std::ostringstream out;
      out << "CentralDifferences: x[" << i << "] = " << x[i] << " is outside its bounds ["
          << lower[i] << ", " << upper[i] << "]";
      throw std::invalid_argument(out.str());
    }
  }
  if (known_value != nullptr && (known_value->f.size() != m || known_value->g.size() != p)) {
    throw std::invalid_argument("CentralDifferences: known_value has the wrong sizes");
  }

  const bool richardson = options.scheme == DifferenceScheme::kRichardson;
  std::vector<Eigen::VectorXd> points;
  auto add_point = [&](int i, double offset) {
    Eigen::VectorXd point = x;
    point[i] += offset;
    points.push_back(std::move(point));
    return static_cast<int>(points.size()) - 1;
  };
  std::vector<Formula> formulas(n);
  for (int i = 0; i < n; ++i) {
    Formula& formula = formulas[i];
    const double width = upper[i] - lower[i];
    if (width == 0.0) continue;  // a fixed variable: zero derivative, no points
    double h = PowerOfTwoNear(options.relative_step * std::max(1.0, std::abs(x[i])));
    int direction = 0;  // 0 central, +1 forward, -1 backward
    if (x[i] - h >= lower[i] && x[i] + h <= upper[i]) {
      direction = 0;
    } else if (x[i] + 2.0 * h <= upper[i]) {
      direction = 1;
    } else if (x[i] - 2.0 * h >= lower[i]) {
      direction = -1;
    } else {
      // The box is narrower than the stencil: shrink h toward the wider side.
      const double room_up = upper[i] - x[i];
      const double room_down = x[i] - lower[i];
      direction = room_up >= room_down ? 1 : -1;
      h = PowerOfTwoAtMost(std::max(room_up, room_down) / 2.0);
    }
    formula.h = h;
    if (direction == 0) {
      if (!richardson) {
        formula.columns = {add_point(i, h), add_point(i, -h)};
        formula.coefficients = {0.5, -0.5};
      } else {
        // (4 D(h/2) - D(h)) / 3 with D(s) = (f(x + s) - f(x - s)) / 2s.
        formula.columns = {add_point(i, h), add_point(i, -h), add_point(i, h / 2),
                           add_point(i, -h / 2)};
        formula.coefficients = {-1.0 / 6.0, 1.0 / 6.0, 8.0 / 6.0, -8.0 / 6.0};
      }
    } else {
      const double s = direction;
      if (!richardson) {
        // (-3 f(x) + 4 f(x + sh) - f(x + 2sh)) / (2 s h).
        formula.columns = {-1, add_point(i, s * h), add_point(i, 2 * s * h)};
        formula.coefficients = {-1.5 * s, 2.0 * s, -0.5 * s};
      } else {
        // (4 D1(h/2) - D1(h)) / 3 with D1 the one-sided formula above.
        formula.columns = {-1, add_point(i, s * h / 2), add_point(i, s * h), add_point(i, 2 * s * h)};
        formula.coefficients = {-3.5 * s, 16.0 / 3.0 * s, -2.0 * s, 1.0 / 6.0 * s};
      }
    }
  }

  // One batch: the center (unless known) first, then the stencil.
  const bool evaluate_center = known_value == nullptr;
  const int offset = evaluate_center ? 1 : 0;
  Eigen::MatrixXd batch(n, static_cast<Eigen::Index>(points.size()) + offset);
  if (evaluate_center) batch.col(0) = x;
  for (std::size_t k = 0; k < points.size(); ++k) batch.col(static_cast<Eigen::Index>(k) + offset) = points[k];
  Eigen::MatrixXd f, g;
  std::vector<std::uint8_t> ok;
  problem.EvaluateBatch(batch, options.num_threads, &f, &g, &ok);

  GradientEvaluation result;
  result.evaluations = batch.cols();
  for (std::uint8_t column_ok : ok) result.failed_evaluations += column_ok ? 0 : 1;
  if (evaluate_center) {
    result.value.x = x;
    result.value.f = f.col(0);
    result.value.g = g.col(0);
    result.value.ok = ok[0] != 0;
    result.value.constraint_violation = result.value.ok ? ConstraintViolation(result.value.g)
                                                        : std::numeric_limits<double>::infinity();
  } else {
    result.value = *known_value;
  }
  result.ok = result.value.ok;
  for (std::size_t k = static_cast<std::size_t>(offset); k < ok.size(); ++k) result.ok = result.ok && ok[k] != 0;
  result.gradient = Eigen::VectorXd::Zero(n);
  result.jacobian = Eigen::MatrixXd::Zero(p, n);
  if (!result.ok) return result;
  for (int i = 0; i < n; ++i) {
    const Formula& formula = formulas[i];
    for (std::size_t k = 0; k < formula.columns.size(); ++k) {
      const int column = formula.columns[k];
      const double c = formula.coefficients[k] / formula.h;
      if (column < 0) {
        result.gradient[i] += c * result.value.f[0];
        result.jacobian.col(i) += c * result.value.g;
      } else {
        result.gradient[i] += c * f(0, column + offset);
        result.jacobian.col(i) += c * g.col(column + offset);
      }
    }
  }
  return result;
}

GradientEvaluation EvaluateWithGradient(const Problem& problem, const Eigen::VectorXd& x,
                                        const FiniteDifferenceOptions& options,
                                        const PointEvaluation* known_value) {
  const auto* exact = dynamic_cast<const GradientProblem*>(&problem);
  if (exact == nullptr) return CentralDifferences(problem, x, options, known_value);
  GradientEvaluation result;
  if (known_value != nullptr) {
    result.value = *known_value;
  } else {
    result.value = EvaluatePoint(problem, x);
    result.evaluations = 1;
    result.failed_evaluations = result.value.ok ? 0 : 1;
  }
  const int n = problem.NumVariables();
  result.gradient = Eigen::VectorXd::Zero(n);
  result.jacobian = Eigen::MatrixXd::Zero(problem.NumInequalityConstraints(), n);
  result.ok = result.value.ok && exact->Gradient(x, result.gradient, result.jacobian) &&
              result.gradient.allFinite() && result.jacobian.allFinite();
  return result;
}

}  // namespace sera::solvers
