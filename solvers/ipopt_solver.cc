#include "sera/solvers/ipopt_solver.h"

#include <cmath>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "sera/solvers/single_objective_recorder.h"

namespace sera::solvers {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's default nlp_lower_bound_inf / nlp_upper_bound_inf: bounds at or
// beyond them are absent.
constexpr double kIpoptInfinity = 1e19;

const char* StatusName(Ipopt::ApplicationReturnStatus status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "Unknown_Status";
}

// The TNLP Ipopt sees. Every callback catches everything: an exception must
// not unwind through Ipopt's code. It is kept by the recorder, the callback
// returns false, and intermediate_callback stops Ipopt at its next iteration.
class SeraTnlp final : public Ipopt::TNLP {
 public:
  SeraTnlp(const Problem& problem, const IpoptOptions& options, SingleObjectiveRecorder* recorder,
           Eigen::VectorXd initial_point)
      : problem_(problem),
        options_(options),
        recorder_(recorder),
        x0_(std::move(initial_point)),
        n_(problem.NumVariables()),
        p_(problem.NumInequalityConstraints()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = n_;
    m = p_;
    nnz_jac_g = n_ * p_;  // dense: finite differences give every entry
    nnz_h_lag = 0;        // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    try {
      const Eigen::VectorXd lower = problem_.LowerBounds();
      const Eigen::VectorXd upper = problem_.UpperBounds();
      for (Index i = 0; i < n; ++i) {
        x_l[i] = std::max(lower[i], -kIpoptInfinity);
        x_u[i] = std::min(upper[i], kIpoptInfinity);
      }
      for (Index j = 0; j < m; ++j) {
        g_l[j] = -kIpoptInfinity;
        g_u[j] = 0.0;
      }
      return true;
    } catch (...) {
      recorder_->SetException(std::current_exception());
      return false;
    }
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (init_z || init_lambda) return false;  // sera gives no multipliers (no warm start)
    if (init_x) {
      for (Index i = 0; i < n; ++i) x[i] = x0_[i];
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    const GradientEvaluation* e = Evaluate(n, x, false);
    if (e == nullptr || !e->value.ok) return false;
    obj_value = e->value.f[0];
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const GradientEvaluation* e = Evaluate(n, x, false);
    if (e == nullptr || !e->value.ok) return false;
    for (Index j = 0; j < m; ++j) g[j] = e->value.g[j];
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    const GradientEvaluation* e = Evaluate(n, x, true);
    if (e == nullptr || !e->ok) return false;
    for (Index i = 0; i < n; ++i) grad_f[i] = e->gradient[i];
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      // Structure: dense, row-major.
      for (Index j = 0; j < m; ++j) {
        for (Index i = 0; i < n; ++i) {
          iRow[j * n + i] = j;
          jCol[j * n + i] = i;
        }
      }
      return true;
    }
    const GradientEvaluation* e = Evaluate(n, x, true);
    if (e == nullptr || !e->ok) return false;
    for (Index j = 0; j < m; ++j) {
      for (Index i = 0; i < n; ++i) values[j * n + i] = e->jacobian(j, i);
    }
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number, Number, Number, Number,
                             Number, Number, Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = std::max(iterations_, static_cast<int>(iter));
    if (recorder_->stop() != CallbackStop::kNone) return false;
    // Stop before an iteration whose new gradient could not be paid for.
    if (options_.max_evaluations > 0) {
      const bool exact = dynamic_cast<const GradientProblem*>(&problem_) != nullptr;
      const std::int64_t next =
          1 + (exact ? 0 : StencilEvaluations(n_, options_.finite_difference.scheme));
      if (recorder_->evaluations() + next > options_.max_evaluations) {
        recorder_->SetBudgetStop();
        return false;
      }
    }
    return recorder_->CheckLimits();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    try {
      final_x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    } catch (...) {
      recorder_->SetException(std::current_exception());
    }
  }

  int iterations() const { return iterations_; }
  const std::optional<Eigen::VectorXd>& final_x() const { return final_x_; }

 private:
  const GradientEvaluation* Evaluate(Index n, const Number* x, bool need_gradient) {
    try {
      const Eigen::VectorXd point = Eigen::Map<const Eigen::VectorXd>(x, n);
      const GradientEvaluation* e = recorder_->Evaluate(point, need_gradient);
      if (e != nullptr && need_gradient && e->value.ok && !e->ok) recorder_->SetGradientFailure(point);
      return e;
    } catch (...) {
      recorder_->SetException(std::current_exception());
      return nullptr;
    }
  }

  const Problem& problem_;
  const IpoptOptions& options_;
  SingleObjectiveRecorder* recorder_;
  Eigen::VectorXd x0_;
  int n_, p_;
  int iterations_ = 0;
  std::optional<Eigen::VectorXd> final_x_;
};

bool ParseNumber(const std::string& text, double* value) {
  std::istringstream in(text);
  in >> *value;
  return !in.fail() && (in >> std::ws).eof();
}

bool ParseInteger(const std::string& text, Index* value) {
  std::istringstream in(text);
  long long parsed = 0;
  in >> parsed;
  if (in.fail() || !(in >> std::ws).eof()) return false;
  if (parsed < std::numeric_limits<Index>::min() || parsed > std::numeric_limits<Index>::max()) return false;
  *value = static_cast<Index>(parsed);
  return true;
}

std::string Range(const Ipopt::RegisteredOption& option) {
  std::ostringstream out;
  const bool is_number = option.Type() == Ipopt::OT_Number;
  if (option.HasLower()) {
    out << (is_number && option.LowerStrict() ? "(" : "[");
    if (is_number) out << option.LowerNumber(); else out << option.LowerInteger();
  } else {
    out << "(-inf";
  }
  out << ", ";
  if (option.HasUpper()) {
    if (is_number) out << option.UpperNumber(); else out << option.UpperInteger();
    out << (is_number && option.UpperStrict() ? ")" : "]");
  } else {
    out << "+inf)";
  }
  return out.str();
}

// Sets sera's defaults, the typed fields and the named options on app.
// Returns false and says which option is wrong.
bool ConfigureApplication(Ipopt::IpoptApplication& app, const IpoptOptions& options, std::string* why) {
  Ipopt::SmartPtr<Ipopt::OptionsList> list = app.Options();
  list->SetStringValue("hessian_approximation", "limited-memory");
  list->SetStringValue("sb", "yes");
  list->SetNumericValue("tol", options.tolerance);
  list->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  list->SetIntegerValue("max_iter", options.max_iterations);
  std::ostringstream out;
  for (const auto& [name, value] : options.ipopt_options) {
    if (name == "tol" || name == "max_iter" || name == "constr_viol_tol") {
      const char* field = name == "tol" ? "tolerance" : name == "max_iter" ? "max_iterations"
                                                                             : "constraint_tolerance";
      out << "ipopt_options['" << name << "']: set it through IpoptOptions::" << field;
      break;
    }
    if (name == "hessian_approximation" && value != "limited-memory") {
      out << "ipopt_options['hessian_approximation']: expected limited-memory (sera's problems give "
             "no second derivatives), got '" << value << "'";
      break;
    }
    Ipopt::SmartPtr<const Ipopt::RegisteredOption> option = app.RegOptions()->GetOption(name);
    if (!Ipopt::IsValid(option)) {
      out << "ipopt_options: unknown Ipopt option '" << name << "'";
      break;
    }
    bool ok = false;
    switch (option->Type()) {
      case Ipopt::OT_Number: {
        double number = 0.0;
        if (!ParseNumber(value, &number)) {
          out << "ipopt_options['" << name << "']: expected a number, got '" << value << "'";
        } else if (!option->IsValidNumberSetting(number)) {
          out << "ipopt_options['" << name << "']: expected a value in " << Range(*option) << ", got "
              << value;
        } else {
          ok = list->SetNumericValue(name, number);
        }
        break;
      }
      case Ipopt::OT_Integer: {
        Index integer = 0;
        if (!ParseInteger(value, &integer)) {
          out << "ipopt_options['" << name << "']: expected an integer, got '" << value << "'";
        } else if (!option->IsValidIntegerSetting(integer)) {
          out << "ipopt_options['" << name << "']: expected an integer in " << Range(*option)
              << ", got " << value;
        } else {
          ok = list->SetIntegerValue(name, integer);
        }
        break;
      }
      case Ipopt::OT_String: {
        if (!option->IsValidStringSetting(value)) {
          out << "ipopt_options['" << name << "']: expected one of";
          for (const auto& entry : option->GetValidStrings()) out << " " << entry.value_;
          out << ", got '" << value << "'";
        } else {
          ok = list->SetStringValue(name, value);
        }
        break;
      }
      default: out << "ipopt_options['" << name << "']: option of unknown type"; break;
    }
    if (!ok) {
      if (out.str().empty()) out << "ipopt_options['" << name << "']: Ipopt refused '" << value << "'";
      break;
    }
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

}  // namespace

bool IpoptOptions::IsValid(std::string* why) const {
  std::ostringstream out;
  if (max_iterations < 0) {
    out << "max_iterations: expected a value >= 0, got " << max_iterations;
  } else if (max_evaluations < 0) {
    out << "max_evaluations: expected a value >= 0 (0 = no limit), got " << max_evaluations;
  } else if (!(max_time_s >= 0.0 && std::isfinite(max_time_s))) {
    out << "max_time_s: expected a finite value >= 0 (0 = no limit), got " << max_time_s;
  } else if (!(tolerance > 0.0 && std::isfinite(tolerance))) {
    out << "tolerance: expected a finite value > 0, got " << tolerance;
  } else if (!(constraint_tolerance > 0.0 && std::isfinite(constraint_tolerance))) {
    out << "constraint_tolerance: expected a finite value > 0, got " << constraint_tolerance;
  } else {
    std::string fd_why;
    if (!finite_difference.IsValid(&fd_why)) out << fd_why;
  }
  if (out.str().empty()) return true;
  if (why != nullptr) *why = out.str();
  return false;
}

bool IpoptSolver::ValidateOptions(const Problem& problem, std::string* why) const {
  if (!options_.IsValid(why)) return false;
  std::ostringstream out;
  const int n = problem.NumVariables();
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  if (problem.NumObjectives() != 1) {
    out << "problem '" << problem.Name() << "': Ipopt minimises one objective, the problem has "
        << problem.NumObjectives() << "; scalarise it first (e.g. a weighted sum)";
  } else if (options_.initial_point.size() != 0 && options_.initial_point.size() != n) {
    out << "initial_point: expected " << n << " values, got " << options_.initial_point.size();
  } else if (options_.initial_point.size() == 0 && !(lower.allFinite() && upper.allFinite())) {
    out << "initial_point: needed when a bound is infinite (the default is the middle of the box)";
  } else {
    for (int i = 0; i < options_.initial_point.size(); ++i) {
      const double x = options_.initial_point[i];
      if (!(x >= lower[i] && x <= upper[i])) {
        out << "initial_point[" << i << "]: expected a value in [" << lower[i] << ", " << upper[i]
            << "], got " << x;
        break;
      }
    }
  }
  if (!out.str().empty()) {
    if (why != nullptr) *why = out.str();
    return false;
  }
  // The named options are checked against a scratch application's registry.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> scratch = new Ipopt::IpoptApplication(false, false);
  return ConfigureApplication(*scratch, options_, why);
}

void IpoptSolver::DoSolve(const Problem& problem, Summary* summary) {
  last_status_.clear();
  const int n = problem.NumVariables();
  const Eigen::VectorXd lower = problem.LowerBounds();
  const Eigen::VectorXd upper = problem.UpperBounds();
  const Eigen::VectorXd x0 = options_.initial_point.size() == n ? options_.initial_point
                                                                : Eigen::VectorXd(0.5 * (lower + upper));

  SingleObjectiveRecorder::Settings settings;
  settings.finite_difference = options_.finite_difference;
  settings.max_evaluations = options_.max_evaluations;
  settings.max_time_s = options_.max_time_s;
  settings.stop_requested = options_.stop_requested;
  settings.constraint_tolerance = options_.constraint_tolerance;
  SingleObjectiveRecorder recorder(problem, settings);

  // No console journal, no option file: a solver never prints nor reads files.
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(false, false);
  // Options first: Initialize opens the journals an output_file asks for.
  std::string why;
  if (!ConfigureApplication(*app, options_, &why)) {
    summary->termination = TerminationType::kInvalidInput;
    summary->message = why;
    return;
  }
  Ipopt::ApplicationReturnStatus status = app->Initialize("");
  if (status != Ipopt::Solve_Succeeded) {
    throw std::runtime_error(std::string("Ipopt Initialize failed: ") + StatusName(status));
  }
  Ipopt::SmartPtr<SeraTnlp> tnlp = new SeraTnlp(problem, options_, &recorder, x0);
  status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(tnlp)));
  last_status_ = StatusName(status);
  summary->iterations = tnlp->iterations();

  // Ipopt's own point when it converged; otherwise the best point evaluated.
  std::optional<Solution> solution;
  const bool converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
                         status == Ipopt::Feasible_Point_Found ||
                         status == Ipopt::Search_Direction_Becomes_Too_Small;
  if (converged && recorder.stop() == CallbackStop::kNone && tnlp->final_x()) {
    const GradientEvaluation* final_point = recorder.Find(*tnlp->final_x());
    if (final_point == nullptr) final_point = recorder.Evaluate(*tnlp->final_x(), false);
    if (final_point != nullptr) solution = SingleObjectiveRecorder::ToSolution(final_point->value);
  }
  recorder.Fill(summary, solution);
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
      switch (status) {
        case Ipopt::Solve_Succeeded:
          summary->termination = TerminationType::kConverged;
          message << "optimal to tolerance = " << options_.tolerance;
          break;
        case Ipopt::Solved_To_Acceptable_Level:
          summary->termination = TerminationType::kConverged;
          message << "solved to Ipopt's acceptable level (looser than tolerance)";
          break;
        case Ipopt::Feasible_Point_Found:
          summary->termination = TerminationType::kConverged;
          message << "feasible point found";
          break;
        case Ipopt::Search_Direction_Becomes_Too_Small:
          // Like NLopt's round-off stop: no further progress is possible.
          summary->termination = TerminationType::kConverged;
          message << "search direction became too small: no further progress possible; the point is kept";
          break;
        case Ipopt::Maximum_Iterations_Exceeded:
          summary->termination = TerminationType::kMaxIterations;
          message << "iteration limit max_iterations = " << options_.max_iterations << " reached";
          break;
        case Ipopt::Maximum_CpuTime_Exceeded:
          summary->termination = TerminationType::kMaxEvaluations;
          message << "Ipopt's max_cpu_time reached";
          break;
        case Ipopt::Infeasible_Problem_Detected:
          summary->termination = TerminationType::kFailure;
          message << "infeasible: Ipopt converged to a point of locally minimal constraint violation";
          break;
        case Ipopt::Not_Enough_Degrees_Of_Freedom:
        case Ipopt::Invalid_Problem_Definition:
        case Ipopt::Invalid_Option:
          summary->termination = TerminationType::kInvalidInput;
          message << "Ipopt rejected the problem or its options";
          break;
        case Ipopt::User_Requested_Stop:
          summary->termination = TerminationType::kUserRequested;
          message << "stopped";
          break;
        default:
          summary->termination = TerminationType::kFailure;
          message << "Ipopt failed";
          break;
      }
  }
  if (summary->termination == TerminationType::kConverged &&
      (summary->solutions.empty() || !recorder.IsFeasibleWithinTolerance(summary->solutions[0]))) {
    summary->termination = TerminationType::kFailure;
    message.str("");
    message << "no feasible point found: smallest constraint violation "
            << (summary->solutions.empty() ? HUGE_VAL : summary->solutions[0].constraint_violation)
            << " > constraint_tolerance = " << options_.constraint_tolerance;
  }
  summary->message = message.str() + " [" + last_status_ + "]";
}

}  // namespace sera::solvers
