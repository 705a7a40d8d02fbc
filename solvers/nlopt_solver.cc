#include "sera/solvers/nlopt_solver.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <nlopt.h>

#include "sera/solvers/single_objective_recorder.h"

namespace sera::solvers {
namespace {

// RAII for nlopt_opt: every handle is destroyed on every path.
struct NloptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using NloptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, NloptDeleter>;

std::string Upper(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  std::replace(text.begin(), text.end(), '-', '_');
  return text;
}

const std::map<std::string, std::string>& Aliases() {
  static const std::map<std::string, std::string> aliases = {
      {"BOBYQA", "LN_BOBYQA"},     {"COBYLA", "LN_COBYLA"},   {"NELDERMEAD", "LN_NELDERMEAD"},
      {"NELDER_MEAD", "LN_NELDERMEAD"}, {"SBPLX", "LN_SBPLX"}, {"NEWUOA", "LN_NEWUOA_BOUND"},
      {"PRAXIS", "LN_PRAXIS"},     {"CRS2", "GN_CRS2_LM"},    {"ISRES", "GN_ISRES"},
      {"DIRECT", "GN_DIRECT"},     {"DIRECT_L", "GN_DIRECT_L"}, {"ESCH", "GN_ESCH"},
      {"LBFGS", "LD_LBFGS"},       {"SLSQP", "LD_SLSQP"},     {"MMA", "LD_MMA"},
      {"CCSAQ", "LD_CCSAQ"},       {"TNEWTON", "LD_TNEWTON_PRECOND_RESTART"},
      {"VAR2", "LD_VAR2"},         {"MLSL", "G_MLSL"},
  };
  return aliases;
}

nlopt_algorithm AlgorithmOf(const std::string& canonical) {
  return nlopt_algorithm_from_string(canonical.c_str());
}

bool NeedsLocalOptimizer(const std::string& canonical) {
  return canonical.find("AUGLAG") != std::string::npos || canonical.find("MLSL") != std::string::npos;
}

bool IsGlobal(const std::string& canonical) { return !canonical.empty() && canonical[0] == 'G'; }

// What the C callbacks reach through their void* argument.
struct CallbackData {
  SingleObjectiveRecorder* recorder = nullptr;
  nlopt_opt opt = nullptr;
};

// NLopt's C callbacks. Nothing may propagate out of them: every exception is
// caught, kept by the recorder and NLopt is told to stop; DoSolve rethrows it
// after nlopt_optimize has returned.
double Objective(unsigned n, const double* x, double* gradient, void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  try {
    const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(x, n);
    const GradientEvaluation* e = d->recorder->Evaluate(point, gradient != nullptr);
    if (e == nullptr) {
      nlopt_force_stop(d->opt);
      return HUGE_VAL;
    }
    if (gradient != nullptr) {
      if (e->value.ok && !e->ok) {
        d->recorder->SetGradientFailure(point);
        nlopt_force_stop(d->opt);
        return HUGE_VAL;
      }
      Eigen::Map<Eigen::VectorXd>(gradient, n) = e->ok ? e->gradient : Eigen::VectorXd::Zero(n);
    }
    return e->value.ok ? e->value.f[0] : HUGE_VAL;
  } catch (...) {
    d->recorder->SetException(std::current_exception());
    nlopt_force_stop(d->opt);
    return HUGE_VAL;
  }
}

void Constraints(unsigned m, double* result, unsigned n, const double* x, double* gradient,
                 void* data) noexcept {
  auto* d = static_cast<CallbackData*>(data);
  try {
    const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(x, n);
    const GradientEvaluation* e = d->recorder->Evaluate(point, gradient != nullptr);
    if (e == nullptr) {
      nlopt_force_stop(d->opt);
      std::fill(result, result + m, HUGE_VAL);
      return;
    }
    if (gradient != nullptr && e->value.ok && !e->ok) {
      d->recorder->SetGradientFailure(point);
      nlopt_force_stop(d->opt);
      std::fill(result, result + m, HUGE_VAL);
      return;
    }
    if (e->value.ok) {
      Eigen::Map<Eigen::VectorXd>(result, m) = e->value.g;
    } else {
      std::fill(result, result + m, HUGE_VAL);
    }
    if (gradient != nullptr) {
      // NLopt wants the m x n Jacobian row-major: gradient[j n + i] = dg_j/dx_i.
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      Eigen::Map<RowMajor> jacobian(gradient, m, n);
      if (e->ok) {
        jacobian = e->jacobian;
      } else {
        jacobian.setZero();
      }
    }
  } catch (...) {
    d->recorder->SetException(std::current_exception());
    nlopt_force_stop(d->opt);
    std::fill(result, result + m, HUGE_VAL);
  }
}

std::string ResultName(nlopt_result result) {
  const char* name = nlopt_result_to_string(result);
  return name != nullptr ? std::string("NLOPT_") + name : "NLOPT_" + std::to_string(result);
}

void SetStoppingCriteria(nlopt_opt opt, const NloptOptions& options) {
  nlopt_set_ftol_rel(opt, options.relative_ftol);
  nlopt_set_ftol_abs(opt, options.absolute_ftol);
  nlopt_set_xtol_rel(opt, options.relative_xtol);
  nlopt_set_xtol_abs1(opt, options.absolute_xtol);
}

// Throws std::runtime_error with NLopt's own message when a set-up call fails.
void Check(nlopt_result result, nlopt_opt opt, const char* what) {
  if (result >= 0) return;
  const char* message = nlopt_get_errmsg(opt);
  throw std::runtime_error(std::string("NLopt ") + what + " failed: " + ResultName(result) +
                           (message != nullptr ? std::string(" (") + message + ")" : ""));
}

}  // namespace

std::vector<std::string> NloptAlgorithmNames() {
  std::vector<std::string> names;
  for (int a = 0; a < NLOPT_NUM_ALGORITHMS; ++a) {
    const char* name = nlopt_algorithm_to_string(static_cast<nlopt_algorithm>(a));
    if (name != nullptr) names.emplace_back(name);
  }
  return names;
}

std::string ResolveNloptAlgorithm(const std::string& name) {
  const std::string upper = Upper(name);
  const auto alias = Aliases().find(upper);
  if (alias != Aliases().end()) return alias->second;
  for (const std::string& known : NloptAlgorithmNames()) {
    if (known == upper) return known;
  }
  std::ostringstream out;
  out << "algorithm: unknown NLopt algorithm '" << name << "'; expected an NLopt name such as "
      << "LN_BOBYQA or LD_SLSQP (NloptAlgorithmNames() lists all) or one of the aliases";
  for (const auto& [short_name, canonical] : Aliases()) out << " " << short_name;
  throw std::invalid_argument(out.str());
}

bool NloptAlgorithmUsesGradient(const std::string& canonical_name) {
  return canonical_name.rfind("LD_", 0) == 0 || canonical_name.rfind("GD_", 0) == 0;
}

bool NloptAlgorithmSupportsInequalities(const std::string& canonical_name) {
  NloptHandle probe(nlopt_create(AlgorithmOf(canonical_name), 1));
  if (!probe) return false;
  const double tolerance = 0.0;
  const nlopt_result result = nlopt_add_inequality_mconstraint(probe.get(), 1, &Constraints, nullptr,
                                                               &tolerance);
  return result >= 0;
}

bool NloptOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  auto resolves = [&](const std::string& name, const char* field) {
    try {
      ResolveNloptAlgorithm(name);
      return true;
    } catch (const std::invalid_argument& e) {
      out << field << std::string(e.what()).substr(std::string("algorithm").size());
      return false;
    }
  };
  if (!resolves(algorithm, "algorithm")) {
  } else if (!local_algorithm.empty() && !resolves(local_algorithm, "local_algorithm")) {
  } else if (NeedsLocalOptimizer(ResolveNloptAlgorithm(algorithm)) && local_algorithm.empty()) {
    out << "local_algorithm: algorithm " << ResolveNloptAlgorithm(algorithm)
        << " needs a subsidiary algorithm (e.g. LN_BOBYQA or LD_LBFGS), got none";
  } else if (!(relative_ftol >= 0.0 && relative_ftol < 1.0)) {
    out << "relative_ftol: expected a value in [0, 1), got " << relative_ftol;
  } else if (!(absolute_ftol >= 0.0 && std::isfinite(absolute_ftol))) {
    out << "absolute_ftol: expected a finite value >= 0, got " << absolute_ftol;
  } else if (!(relative_xtol >= 0.0 && relative_xtol < 1.0)) {
    out << "relative_xtol: expected a value in [0, 1), got " << relative_xtol;
  } else if (!(absolute_xtol >= 0.0 && std::isfinite(absolute_xtol))) {
    out << "absolute_xtol: expected a finite value >= 0, got " << absolute_xtol;
  } else if (std::isnan(stop_value)) {
    out << "stop_value: expected a number or -inf, got NaN";
  } else if (max_evaluations < 1) {
    out << "max_evaluations: expected a value >= 1, got " << max_evaluations;
  } else if (!(max_time_s >= 0.0 && std::isfinite(max_time_s))) {
    out << "max_time_s: expected a finite value >= 0 (0 = no limit), got " << max_time_s;
  } else if (!(constraint_tolerance >= 0.0 && std::isfinite(constraint_tolerance))) {
    out << "constraint_tolerance: expected a finite value >= 0, got " << constraint_tolerance;
  } else if (population < 0) {
    out << "population: expected a value >= 0 (0 = NLopt's default), got " << population;
  } else {
    std::string fd_why;
    if (!finite_difference.IsValid(&fd_why)) out << fd_why;
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

std::string NloptSolver::Name() const {
  try {
    return "nlopt/" + ResolveNloptAlgorithm(options_.algorithm);
  } catch (const std::invalid_argument&) {
    return "nlopt/" + options_.algorithm;
  }
}

bool NloptSolver::ValidateOptions(const Problem& problem, std::string* why) const {
  if (!options_.IsValid(why)) return false;
  std::ostringstream out;
  const int n = problem.NumVariables();
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  const std::string algorithm = ResolveNloptAlgorithm(options_.algorithm);
  const bool bounded = lower.allFinite() && upper.allFinite();
  if (problem.NumObjectives() != 1) {
    out << "problem '" << problem.Name() << "': NLopt minimises one objective, the problem has "
        << problem.NumObjectives() << "; scalarise it first (e.g. a weighted sum)";
  } else if (problem.NumInequalityConstraints() > 0 && !NloptAlgorithmSupportsInequalities(algorithm)) {
    out << "algorithm: " << algorithm << " does not support inequality constraints, and problem '"
        << problem.Name() << "' has " << problem.NumInequalityConstraints()
        << "; use one that does: LN_COBYLA, LD_SLSQP, LD_MMA, LD_CCSAQ, GN_ISRES, GN_ORIG_DIRECT, "
           "or AUGLAG with a local_algorithm";
  } else if (IsGlobal(algorithm) && !bounded) {
    out << "algorithm: " << algorithm << " is a global algorithm and needs finite bounds; problem '"
        << problem.Name() << "' has an infinite bound";
  } else if (options_.initial_point.size() != 0 && options_.initial_point.size() != n) {
    out << "initial_point: expected " << n << " values, got " << options_.initial_point.size();
  } else if (options_.initial_point.size() == 0 && !bounded) {
    out << "initial_point: needed when a bound is infinite (the default is the middle of the box)";
  } else if (options_.initial_step.size() != 0 && options_.initial_step.size() != n) {
    out << "initial_step: expected " << n << " values, got " << options_.initial_step.size();
  } else {
    for (int i = 0; i < options_.initial_point.size(); ++i) {
      const double x = options_.initial_point[i];
      if (!(x >= lower[i] && x <= upper[i])) {
        out << "initial_point[" << i << "]: expected a value in [" << lower[i] << ", " << upper[i]
            << "], got " << x;
        break;
      }
    }
    for (int i = 0; out.str().empty() && i < options_.initial_step.size(); ++i) {
      if (!(options_.initial_step[i] > 0.0 && std::isfinite(options_.initial_step[i]))) {
        out << "initial_step[" << i << "]: expected a finite value > 0, got " << options_.initial_step[i];
      }
    }
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

void NloptSolver::DoSolve(const Problem& problem, Summary* summary) {
  last_result_.clear();
  const int n = problem.NumVariables();
  const int p = problem.NumInequalityConstraints();
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  const std::string algorithm = ResolveNloptAlgorithm(options_.algorithm);

  NloptHandle opt(nlopt_create(AlgorithmOf(algorithm), static_cast<unsigned>(n)));
  if (!opt) throw std::runtime_error("nlopt_create(" + algorithm + ") failed");

  SingleObjectiveRecorder::Settings settings;
  settings.finite_difference = options_.finite_difference;
  settings.max_evaluations = options_.max_evaluations;
  settings.max_time_s = options_.max_time_s;
  settings.stop_requested = options_.stop_requested;
  settings.constraint_tolerance = options_.constraint_tolerance;
  SingleObjectiveRecorder recorder(problem, settings);
  CallbackData data{&recorder, opt.get()};

  Check(nlopt_set_lower_bounds(opt.get(), lower.data()), opt.get(), "set_lower_bounds");
  Check(nlopt_set_upper_bounds(opt.get(), upper.data()), opt.get(), "set_upper_bounds");
  Check(nlopt_set_min_objective(opt.get(), &Objective, &data), opt.get(), "set_min_objective");
  if (p > 0) {
    const std::vector<double> tolerances(p, options_.constraint_tolerance);
    Check(nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(p), &Constraints, &data,
                                           tolerances.data()),
          opt.get(), "add_inequality_mconstraint");
  }
  SetStoppingCriteria(opt.get(), options_);
  nlopt_set_stopval(opt.get(), options_.stop_value);
  // NLopt counts objective calls; sera counts Problem evaluations (stencils
  // included) and stops on its own count. One NLopt call costs at least one
  // evaluation, so NLopt's limit never binds before sera's.
  nlopt_set_maxeval(opt.get(), static_cast<int>(std::min<std::int64_t>(options_.max_evaluations, 2000000000)));
  if (options_.population > 0) {
    Check(nlopt_set_population(opt.get(), static_cast<unsigned>(options_.population)), opt.get(),
          "set_population");
  }
  Eigen::VectorXd x = options_.initial_point.size() == n ? options_.initial_point
                                                         : Eigen::VectorXd(0.5 * (lower + upper));
  Eigen::VectorXd step = options_.initial_step;
  if (step.size() != n) {
    // NLopt's heuristic takes 3/4 of the distance to a nearer bound, which is
    // next to nothing for a variable resting just above its bound (a gain
    // that a previous solve drove to 1e-17): derivative-free methods then
    // never move it. Keep every step at 1% of the box or more.
    step.resize(n);
    Check(nlopt_get_initial_step(opt.get(), x.data(), step.data()), opt.get(), "get_initial_step");
    for (int i = 0; i < n; ++i) {
      if (std::isfinite(upper[i] - lower[i]) && upper[i] > lower[i]) {
        step[i] = std::max(step[i], 0.01 * (upper[i] - lower[i]));
      }
    }
  }
  Check(nlopt_set_initial_step(opt.get(), step.data()), opt.get(), "set_initial_step");
  if (!options_.local_algorithm.empty()) {
    const std::string local = ResolveNloptAlgorithm(options_.local_algorithm);
    NloptHandle local_opt(nlopt_create(AlgorithmOf(local), static_cast<unsigned>(n)));
    if (!local_opt) throw std::runtime_error("nlopt_create(" + local + ") failed");
    SetStoppingCriteria(local_opt.get(), options_);
    nlopt_set_initial_step(local_opt.get(), step.data());
    // NLopt copies the local optimiser; local_opt is freed at the end of scope.
    Check(nlopt_set_local_optimizer(opt.get(), local_opt.get()), opt.get(), "set_local_optimizer");
  }
  nlopt_srand(static_cast<unsigned long>(options_.seed));

  double minimum = HUGE_VAL;
  const nlopt_result result = nlopt_optimize(opt.get(), x.data(), &minimum);
  last_result_ = ResultName(result);

  recorder.Fill(summary);
  summary->iterations = recorder.points();
  if (recorder.stop() == CallbackStop::kException) std::rethrow_exception(recorder.exception());

  std::ostringstream message;
  switch (recorder.stop()) {
    case CallbackStop::kEvaluationBudget:
    case CallbackStop::kTimeLimit:
      summary->termination = TerminationType::kMaxEvaluations;
      message << recorder.StopMessage();
      break;
    case CallbackStop::kUserRequested:
      summary->termination = TerminationType::kUserRequested;
      message << recorder.StopMessage();
      break;
    case CallbackStop::kGradientFailure:
      summary->termination = TerminationType::kFailure;
      message << recorder.StopMessage();
      break;
    case CallbackStop::kException: break;  // rethrown above
    case CallbackStop::kNone:
      switch (result) {
        case NLOPT_SUCCESS: summary->termination = TerminationType::kConverged; message << "success"; break;
        case NLOPT_STOPVAL_REACHED:
          summary->termination = TerminationType::kConverged;
          message << "stop_value = " << options_.stop_value << " reached";
          break;
        case NLOPT_FTOL_REACHED:
          summary->termination = TerminationType::kConverged;
          message << "f tolerance met (relative_ftol = " << options_.relative_ftol
                  << ", absolute_ftol = " << options_.absolute_ftol << ")";
          break;
        case NLOPT_XTOL_REACHED:
          summary->termination = TerminationType::kConverged;
          message << "x tolerance met (relative_xtol = " << options_.relative_xtol
                  << ", absolute_xtol = " << options_.absolute_xtol << ")";
          break;
        case NLOPT_MAXEVAL_REACHED:
          summary->termination = TerminationType::kMaxEvaluations;
          message << "evaluation budget max_evaluations = " << options_.max_evaluations << " used up";
          break;
        case NLOPT_MAXTIME_REACHED:
          summary->termination = TerminationType::kMaxEvaluations;
          message << "time limit max_time_s = " << options_.max_time_s << " s reached";
          break;
        case NLOPT_ROUNDOFF_LIMITED:
          // Round-off stopped progress, not the method: the best point is as
          // good as NLopt could make it, and stays usable.
          summary->termination = TerminationType::kConverged;
          message << "round-off limited: progress stopped by floating-point round-off; the best point "
                     "is kept";
          break;
        case NLOPT_INVALID_ARGS: {
          summary->termination = TerminationType::kInvalidInput;
          const char* text = nlopt_get_errmsg(opt.get());
          message << "NLopt rejected its arguments" << (text != nullptr ? std::string(": ") + text : "");
          break;
        }
        case NLOPT_OUT_OF_MEMORY: summary->termination = TerminationType::kFailure; message << "out of memory"; break;
        case NLOPT_FORCED_STOP:
        case NLOPT_FAILURE:
        default: {
          summary->termination = TerminationType::kFailure;
          const char* text = nlopt_get_errmsg(opt.get());
          message << "NLopt failed" << (text != nullptr ? std::string(": ") + text : "");
          break;
        }
      }
  }
  if (summary->termination == TerminationType::kConverged &&
      (!recorder.has_best() || !recorder.IsFeasibleWithinTolerance(recorder.best()))) {
    summary->termination = TerminationType::kFailure;
    message.str("");
    message << "no feasible point found: " << algorithm << " ended (" << last_result_
            << ") with smallest constraint violation "
            << (recorder.has_best() ? recorder.best().constraint_violation : HUGE_VAL)
            << " > constraint_tolerance = " << options_.constraint_tolerance;
  }
  summary->message = message.str() + " [" + last_result_ + "]";
}

}  // namespace sera::solvers
