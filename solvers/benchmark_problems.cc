#include "sera/solvers/benchmark_problems.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sera/solvers/indicators.h"

namespace sera::solvers {
namespace {

constexpr double kPi = std::numbers::pi;

bool AllAtLeast(const Eigen::VectorXd& reference, const Eigen::VectorXd& bound) {
  return reference.size() == bound.size() && (reference.array() >= bound.array()).all();
}

void CheckReference(const Eigen::VectorXd& reference, int m, const std::string& name) {
  if (reference.size() != m) {
    throw std::invalid_argument(name + ": expected a reference point of dim " + std::to_string(m) +
                                ", got dim " + std::to_string(reference.size()));
  }
}

double Binomial(int n, int k) {
  double result = 1.0;
  for (int i = 1; i <= k; ++i) result = result * (n - k + i) / i;
  return result;
}

// Smallest lattice resolution H with at least num_points lattice points.
int DivisionsFor(int m, int num_points) {
  int h = 1;
  while (Binomial(h + m - 1, m - 1) < num_points) ++h;
  return h;
}

}  // namespace

double BenchmarkProblem::TrueFrontHypervolume(const Eigen::VectorXd& reference) const {
  CheckReference(reference, NumObjectives(), Name());
  const int m = NumObjectives();
  const int dense = m == 2 ? 100000 : (m == 3 ? 20000 : 1000);
  return Hypervolume(SampleTrueFront(dense), reference);
}

// ---------------------------------------------------------------- ZDT

Zdt::Zdt(int number, int num_variables) : number_(number) {
  if (number != 1 && number != 2 && number != 3 && number != 4 && number != 6) {
    throw std::invalid_argument("ZDT: expected problem number 1, 2, 3, 4 or 6, got " +
                                std::to_string(number));
  }
  if (num_variables == 0) num_variables = number <= 3 ? 30 : 10;
  if (num_variables < 2) {
    throw std::invalid_argument("ZDT: expected at least 2 variables, got " +
                                std::to_string(num_variables));
  }
  num_variables_ = num_variables;
}

std::string Zdt::Name() const { return "zdt" + std::to_string(number_); }

Eigen::VectorXd Zdt::LowerBounds() const {
  Eigen::VectorXd lower = Eigen::VectorXd::Zero(num_variables_);
  if (number_ == 4) lower.tail(num_variables_ - 1).setConstant(-5.0);
  return lower;
}

Eigen::VectorXd Zdt::UpperBounds() const {
  Eigen::VectorXd upper = Eigen::VectorXd::Ones(num_variables_);
  if (number_ == 4) upper.tail(num_variables_ - 1).setConstant(5.0);
  return upper;
}

bool Zdt::Evaluate(ConstVectorRef x, VectorRef f, VectorRef /*g*/) const {
  const int n = num_variables_;
  const double tail_sum = x.tail(n - 1).sum();
  double f1 = x[0];
  double g = 1.0 + 9.0 * tail_sum / (n - 1);
  double h = 0.0;
  switch (number_) {
    case 1:
      h = 1.0 - std::sqrt(f1 / g);
      break;
    case 2:
      h = 1.0 - (f1 / g) * (f1 / g);
      break;
    case 3:
      h = 1.0 - std::sqrt(f1 / g) - (f1 / g) * std::sin(10.0 * kPi * f1);
      break;
    case 4: {
      g = 1.0 + 10.0 * (n - 1);
      for (int i = 1; i < n; ++i) g += x[i] * x[i] - 10.0 * std::cos(4.0 * kPi * x[i]);
      h = 1.0 - std::sqrt(f1 / g);
      break;
    }
    case 6: {
      f1 = 1.0 - std::exp(-4.0 * x[0]) * std::pow(std::sin(6.0 * kPi * x[0]), 6);
      g = 1.0 + 9.0 * std::pow(tail_sum / (n - 1), 0.25);
      h = 1.0 - (f1 / g) * (f1 / g);
      break;
    }
    default:
      return false;
  }
  f[0] = f1;
  f[1] = g * h;
  return true;
}

double Zdt::Zdt6MinimumF1() {
  // 1 - exp(-4x) sin^6(6 pi x) is unimodal on [0, 1/6], the lobe holding the
  // global minimum (later lobes are damped by exp(-4x)); golden section.
  static const double minimum = [] {
    auto h = [](double x) { return 1.0 - std::exp(-4.0 * x) * std::pow(std::sin(6.0 * kPi * x), 6); };
    const double ratio = (std::sqrt(5.0) - 1.0) / 2.0;
    double a = 0.0;
    double b = 1.0 / 6.0;
    for (int iteration = 0; iteration < 200 && b - a > 1e-16; ++iteration) {
      const double c = b - ratio * (b - a);
      const double d = a + ratio * (b - a);
      if (h(c) < h(d)) b = d; else a = c;
    }
    return h(0.5 * (a + b));
  }();
  return minimum;
}

Eigen::MatrixXd Zdt::SampleTrueFront(int num_points) const {
  if (num_points < 2) {
    throw std::invalid_argument(Name() + ": expected at least 2 front points, got " +
                                std::to_string(num_points));
  }
  if (number_ == 3) {
    // Sample the curve densely, keep its non-dominated pieces, then take
    // num_points of them evenly by index.
    const int dense = std::max(20000, 20 * num_points);
    std::vector<double> f1s;
    std::vector<double> f2s;
    double lowest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < dense; ++i) {
      const double f1 = static_cast<double>(i) / (dense - 1);
      const double f2 = 1.0 - std::sqrt(f1) - f1 * std::sin(10.0 * kPi * f1);
      if (f2 < lowest) {
        lowest = f2;
        f1s.push_back(f1);
        f2s.push_back(f2);
      }
    }
    const int count = static_cast<int>(f1s.size());
    const int k = std::min(num_points, count);
    Eigen::MatrixXd front(2, k);
    for (int j = 0; j < k; ++j) {
      const int i = k == 1 ? 0 : static_cast<int>(std::llround(static_cast<double>(j) * (count - 1) / (k - 1)));
      front(0, j) = f1s[i];
      front(1, j) = f2s[i];
    }
    return front;
  }
  const double start = number_ == 6 ? Zdt6MinimumF1() : 0.0;
  Eigen::MatrixXd front(2, num_points);
  for (int j = 0; j < num_points; ++j) {
    const double f1 = start + (1.0 - start) * j / (num_points - 1);
    front(0, j) = f1;
    front(1, j) = (number_ == 2 || number_ == 6) ? 1.0 - f1 * f1 : 1.0 - std::sqrt(f1);
  }
  return front;
}

Eigen::VectorXd Zdt::ReferencePoint() const { return Eigen::Vector2d(1.1, 1.1); }

double Zdt::TrueFrontHypervolume(const Eigen::VectorXd& reference) const {
  CheckReference(reference, 2, Name());
  const double r1 = reference[0];
  const double r2 = reference[1];
  // Dominated area = integral over f1 of (r2 - running minimum of the front).
  if ((number_ == 1 || number_ == 4) && r1 >= 1.0 && r2 >= 1.0) return r1 * r2 - 1.0 / 3.0;
  if (number_ == 2 && r1 >= 1.0 && r2 >= 1.0) return r1 * r2 - 2.0 / 3.0;
  if (number_ == 6) {
    const double a = Zdt6MinimumF1();
    if (r1 >= 1.0 && r2 >= 1.0 - a * a) {
      return (r1 - a) * r2 - ((1.0 - a) - (1.0 - a * a * a) / 3.0);
    }
  }
  return BenchmarkProblem::TrueFrontHypervolume(reference);
}

// ---------------------------------------------------------------- DTLZ

Dtlz::Dtlz(int number, int num_objectives, int k) : number_(number), num_objectives_(num_objectives) {
  if (number != 1 && number != 2) {
    throw std::invalid_argument("DTLZ: expected problem number 1 or 2, got " + std::to_string(number));
  }
  if (num_objectives < 2) {
    throw std::invalid_argument("DTLZ: expected at least 2 objectives, got " +
                                std::to_string(num_objectives));
  }
  if (k == 0) k = number == 1 ? 5 : 10;
  if (k < 1) throw std::invalid_argument("DTLZ: expected k >= 1, got " + std::to_string(k));
  k_ = k;
}

std::string Dtlz::Name() const { return "dtlz" + std::to_string(number_); }

Eigen::VectorXd Dtlz::LowerBounds() const { return Eigen::VectorXd::Zero(num_objectives_ + k_ - 1); }

Eigen::VectorXd Dtlz::UpperBounds() const { return Eigen::VectorXd::Ones(num_objectives_ + k_ - 1); }

bool Dtlz::Evaluate(ConstVectorRef x, VectorRef f, VectorRef /*g*/) const {
  const int m = num_objectives_;
  const int n = m + k_ - 1;
  double g = 0.0;
  for (int i = m - 1; i < n; ++i) {
    const double d = x[i] - 0.5;
    g += number_ == 1 ? d * d - std::cos(20.0 * kPi * d) : d * d;
  }
  if (number_ == 1) g = 100.0 * (k_ + g);
  for (int i = 0; i < m; ++i) {
    double value = number_ == 1 ? 0.5 * (1.0 + g) : 1.0 + g;
    for (int j = 0; j < m - 1 - i; ++j) value *= number_ == 1 ? x[j] : std::cos(0.5 * kPi * x[j]);
    if (i > 0) {
      const double last = x[m - 1 - i];
      value *= number_ == 1 ? 1.0 - last : std::sin(0.5 * kPi * last);
    }
    f[i] = value;
  }
  return true;
}

Eigen::MatrixXd Dtlz::SampleTrueFront(int num_points) const {
  if (num_points < 2) {
    throw std::invalid_argument(Name() + ": expected at least 2 front points, got " +
                                std::to_string(num_points));
  }
  Eigen::MatrixXd front = SimplexLattice(num_objectives_, DivisionsFor(num_objectives_, num_points));
  if (number_ == 1) {
    front *= 0.5;
  } else {
    for (Eigen::Index c = 0; c < front.cols(); ++c) front.col(c).normalize();
  }
  return front;
}

Eigen::VectorXd Dtlz::ReferencePoint() const {
  return Eigen::VectorXd::Constant(num_objectives_, number_ == 1 ? 0.55 : 1.1);
}

double Dtlz::TrueFrontHypervolume(const Eigen::VectorXd& reference) const {
  CheckReference(reference, num_objectives_, Name());
  const int m = num_objectives_;
  const double box = reference.prod();
  if (number_ == 1 && AllAtLeast(reference, Eigen::VectorXd::Constant(m, 0.5))) {
    // Everything in the box but the corner simplex sum f < 0.5 is dominated.
    return box - std::pow(0.5, m) / std::tgamma(m + 1.0);
  }
  if (number_ == 2 && AllAtLeast(reference, Eigen::VectorXd::Ones(m))) {
    // Everything in the box but the unit ball's positive orthant.
    return box - std::pow(kPi, 0.5 * m) / std::tgamma(0.5 * m + 1.0) / std::pow(2.0, m);
  }
  return BenchmarkProblem::TrueFrontHypervolume(reference);
}

// ---------------------------------------------------------------- helpers

Eigen::MatrixXd SimplexLattice(int num_objectives, int divisions) {
  if (num_objectives < 1 || divisions < 1) {
    throw std::invalid_argument("simplex lattice: expected >= 1 objectives and divisions, got " +
                                std::to_string(num_objectives) + " and " + std::to_string(divisions));
  }
  std::vector<std::vector<int>> points;
  std::vector<int> current(num_objectives, 0);
  // Enumerate compositions of `divisions` into num_objectives parts.
  std::function<void(int, int)> fill = [&](int index, int left) {
    if (index == num_objectives - 1) {
      current[index] = left;
      points.push_back(current);
      return;
    }
    for (int v = 0; v <= left; ++v) {
      current[index] = v;
      fill(index + 1, left - v);
    }
  };
  fill(0, divisions);
  Eigen::MatrixXd lattice(num_objectives, static_cast<Eigen::Index>(points.size()));
  for (std::size_t c = 0; c < points.size(); ++c) {
    for (int r = 0; r < num_objectives; ++r) lattice(r, c) = static_cast<double>(points[c][r]) / divisions;
  }
  return lattice;
}

std::vector<std::string> BenchmarkProblemNames() {
  return {"zdt1", "zdt2", "zdt3", "zdt4", "zdt6", "dtlz1", "dtlz2"};
}

std::unique_ptr<BenchmarkProblem> MakeBenchmarkProblem(std::string_view name) {
  if (name.size() == 4 && name.substr(0, 3) == "zdt") {
    const char digit = name[3];
    if (digit == '1' || digit == '2' || digit == '3' || digit == '4' || digit == '6') {
      return std::make_unique<Zdt>(digit - '0');
    }
  }
  if (name == "dtlz1") return std::make_unique<Dtlz>(1, 3);
  if (name == "dtlz2") return std::make_unique<Dtlz>(2, 3);
  std::string allowed;
  for (const std::string& n : BenchmarkProblemNames()) allowed += (allowed.empty() ? "" : "|") + n;
  throw std::invalid_argument("unknown benchmark problem '" + std::string(name) + "'; expected one of " +
                              allowed);
}

}  // namespace sera::solvers
