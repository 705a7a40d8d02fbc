#pragma once
// The optimisation problem every sera solver runs: bounds, objectives,
// inequality constraints and evaluation of one point or of a batch.

#include <atomic>
#include <stdexcept>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sera::solvers {

/// A read-only view of a vector: an Eigen::VectorXd or a column of a matrix.
using ConstVectorRef = Eigen::Ref<const Eigen::VectorXd>;
/// A writable view of a vector: an Eigen::VectorXd or a column of a matrix.
using VectorRef = Eigen::Ref<Eigen::VectorXd>;

/// Problem is the interface between what is optimised and how: it states its
/// decision variables through their bounds, its number of objectives (all
/// minimised) and of inequality constraints g_j(x) <= 0, and evaluates points.
/// It never knows which solver runs it. Use it for anything a sera solver
/// should optimise: a benchmark function, the 27-gain PID tuning problem, a
/// scalarised single-objective problem for a gradient solver.
///
///   class Sphere final : public sera::solvers::Problem {
///    public:
///     int NumObjectives() const override { return 1; }
///     Eigen::VectorXd LowerBounds() const override { return Eigen::VectorXd::Constant(3, -5.0); }
///     Eigen::VectorXd UpperBounds() const override { return Eigen::VectorXd::Constant(3, 5.0); }
///     bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef) const override {
///       f[0] = x.squaredNorm(); return true; }
///   };
///
/// Evaluate must be thread-safe (it is const, and the default EvaluateBatch
/// calls it from several OpenMP threads at once) and deterministic: the same x
/// gives the same f and g, whatever the thread. examples/custom_problem.cc shows
/// a complete constrained problem.
class Problem {
 public:
  Problem() = default;
  // A copy starts without a stop flag (it belongs to the Solve in progress).
  Problem(const Problem&) {}
  Problem& operator=(const Problem&) { return *this; }
  virtual ~Problem() = default;

  /// Short name used in reports and checkpoints, e.g. "zdt1".
  virtual std::string Name() const { return "problem"; }

  /// Number of objectives m >= 1, all minimised.
  virtual int NumObjectives() const = 0;

  /// Number of inequality constraints p >= 0; a point is feasible when every
  /// g_j(x) <= 0. Default: unconstrained.
  virtual int NumInequalityConstraints() const { return 0; }

  /// Lower and upper bounds of the decision variables (dim n each, the same
  /// n for both); they define the number of variables n.
  virtual Eigen::VectorXd LowerBounds() const = 0;
  virtual Eigen::VectorXd UpperBounds() const = 0;

  /// Number of decision variables n (the size of LowerBounds()).
  int NumVariables() const { return static_cast<int>(LowerBounds().size()); }

  /// Evaluates one point. x has dim n; f (dim m) and g (dim p) are already
  /// sized and must be filled. Returns false on a numerical failure (a
  /// diverged simulation, a singular matrix): the solver then treats the point
  /// as infeasible with infinite constraint violation. Returning true with a
  /// NaN in f or g counts as a failure too.
  virtual bool Evaluate(ConstVectorRef x, VectorRef f, VectorRef g) const = 0;

  /// Evaluates a batch: x is n x K with one point per column; f (m x K), g
  /// (p x K) and ok (K) are resized here. ok[k] is 1 when point k evaluated
  /// successfully with finite values. The default runs Evaluate for each column
  /// in an OpenMP loop with num_threads threads (1: serial; 0: OpenMP's
  /// default); every column is computed independently, so the results do not
  /// depend on the thread count. An exception thrown by Evaluate is caught
  /// inside the loop and the one of the lowest column rethrown after it.
  /// Override it when a problem evaluates a batch faster as a whole (a
  /// vectorised model, a GPU, MPI ranks); keep results independent of
  /// num_threads.
  virtual void EvaluateBatch(const Eigen::MatrixXd& x, int num_threads, Eigen::MatrixXd* f,
                             Eigen::MatrixXd* g, std::vector<std::uint8_t>* ok) const;

  /// A stop request (SIGINT, SIGTERM) that a long EvaluateBatch polls between
  /// its points, so that a generation of thousands of flights need not
  /// finish first; a solver sets it for the time of a Solve (null: never).
  /// When it is set mid-batch, EvaluateBatch throws EvaluationStopped and
  /// the batch's results are discarded.
  void SetStopFlag(const std::atomic<bool>* flag) const { stop_flag_.store(flag, std::memory_order_relaxed); }
  /// The flag set, for a problem that hands its batches on to another.
  const std::atomic<bool>* StopFlag() const { return stop_flag_.load(std::memory_order_relaxed); }
  bool StopRequested() const {
    const std::atomic<bool>* flag = stop_flag_.load(std::memory_order_relaxed);
    return flag != nullptr && flag->load(std::memory_order_relaxed);
  }

 private:
  // Atomic: Python threads may solve on one problem object at once.
  mutable std::atomic<const std::atomic<bool>*> stop_flag_{nullptr};
};

/// What EvaluateBatch throws when Problem::StopRequested() became true
/// before every point was evaluated.
class EvaluationStopped : public std::runtime_error {
 public:
  EvaluationStopped() : std::runtime_error("evaluation stopped on request before the batch was complete") {}
};

/// Checks what every solver needs of a problem: m >= 1, p >= 0, n >= 1, bounds
/// of equal size, no NaN, lower <= upper. Returns false and says why otherwise.
bool CheckProblem(const Problem& problem, std::string* why);

/// Evaluates one point of a problem and reports it whole; convenient for
/// scoring hand-picked points (e.g. manual gain sets) the same way a solver
/// does. Fields as in Solution (solvers/solver.h).
struct PointEvaluation {
  Eigen::VectorXd x;           ///< dim n
  Eigen::VectorXd f;           ///< dim m
  Eigen::VectorXd g;           ///< dim p
  bool ok = false;             ///< Evaluate returned true and all values are finite
  double constraint_violation = 0.0;  ///< sum_j max(0, g_j); +inf when !ok
};
PointEvaluation EvaluatePoint(const Problem& problem, const Eigen::VectorXd& x);

/// Deb's constraint violation CV(x) = sum_j max(0, g_j(x)) (Deb 2000, eq. (5)
/// with normalised constraints left to the problem). dim g = p.
double ConstraintViolation(ConstVectorRef g);

}  // namespace sera::solvers
