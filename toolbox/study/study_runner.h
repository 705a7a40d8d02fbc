#pragma once
// Running the cases of a study into their folders, resumably, behind two
// small interfaces: a CaseRunner runs one case (the tuning library functions
// do the work), a CaseScheduler hands out the next case (serially a counter,
// under MPI a counter shared by the ranks). Nothing here prints; progress goes
// to a StudyObserver.
//
//   Study study = LoadStudy("examples/studies/arm_lengths.yaml");
//   PrepareStudyFolder(study, "runs/arm_lengths", /*resume=*/false);
//   TuningCaseRunner runner;
//   StudyRunOptions options{.out = "runs/arm_lengths", .runner = &runner};
//   RunStudyCases(study, options);
//   AggregateStudy(study, "runs/arm_lengths");
//
// The folder: <out>/study.json (the parsed study), <out>/cases/<id>/ with
// case.json (the case's spec, first), config.yaml (the case's resolved
// configuration), the runner's outputs and checkpoint, result.json and
// front.csv (each front point's gains, named as in pareto.csv, and its
// objectives), and `done` (written last: a case is finished exactly when its
// `done` exists). `sera simulate --run <case folder> --row K` flies row K.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sera/toolbox/study/study_file.h"

namespace sera::toolbox {

/// What one case produced.
struct CaseOutcome {
  std::string status = "ok";  ///< "ok" or "failed"
  std::string error;          ///< why it failed
  std::vector<std::string> objective_names;  ///< e.g. g1, g2
  /// The flown non-dominated objective vectors, m x K (K = 1 for MPC).
  Eigen::MatrixXd front;
  /// The PID gains' names (tuning::PidGains::GainNames, pareto.csv's gain
  /// columns); empty for a controller without PID gains (MPC).
  std::vector<std::string> gain_names;
  /// The gains of each front point, n x K: column k flies to front.col(k).
  Eigen::MatrixXd front_gains;
  std::int64_t evaluations = 0;  ///< simulations spent
  std::int64_t diverged = 0;     ///< of which diverged
  double wall_time_s = 0.0;      ///< (s) all sessions of the case
  bool resumed = false;          ///< continued from a checkpoint
  nlohmann::json details = nlohmann::json::object();

  /// The summed hard-goal violation a reference row (MPC) reports in
  /// details; unset for a tuning case, whose front holds only points that
  /// meet every hard goal.
  std::optional<double> HardGoalViolation() const {
    if (!details.contains("hard_goal_violation")) return std::nullopt;
    return details["hard_goal_violation"].get<double>();
  }
  bool MissesHardGoals() const { return HardGoalViolation().value_or(0.0) > 0.0; }
};

/// Runs one case. folder exists and holds case.json and config.yaml; the
/// runner may keep a checkpoint there and must resume from it when one is
/// present. Throw on failure: the study records the message and goes on.
class CaseRunner {
 public:
  virtual ~CaseRunner() = default;
  virtual CaseOutcome Run(const Study& study, const StudyCase& c, const std::filesystem::path& folder, int threads,
                          const std::atomic<bool>* stop) = 0;
};

/// Hands out case indices, each exactly once over all workers; nullopt when
/// none is left.
class CaseScheduler {
 public:
  virtual ~CaseScheduler() = default;
  virtual std::optional<int> Next() = 0;
  /// Cases not yet handed out (for the ETA) and the workers sharing them.
  virtual int Remaining() const = 0;
  virtual int Workers() const { return 1; }
};

/// Serial scheduler: 0, 1, ..., n - 1.
class CountingScheduler final : public CaseScheduler {
 public:
  explicit CountingScheduler(int n) : n_(n) {}
  std::optional<int> Next() override { return next_ < n_ ? std::optional<int>(next_++) : std::nullopt; }
  int Remaining() const override { return n_ - next_; }

 private:
  int n_, next_ = 0;
};

struct StudyProgress {
  int finished = 0;  ///< cases this worker finished in this session (failed included)
  int failed = 0;
  int skipped = 0;   ///< already done before this session
  int remaining = 0; ///< not yet handed out, all workers
  double elapsed_s = 0.0;
  double eta_s = -1.0;  ///< < 0: unknown
};

class StudyObserver {
 public:
  virtual ~StudyObserver() = default;
  virtual void OnCaseFinished(const StudyCase& c, const CaseOutcome& outcome, const StudyProgress& progress) = 0;
};

struct StudyRunOptions {
  std::filesystem::path out;
  int threads = 0;                       ///< per case (OpenMP), 0: all cores
  CaseRunner* runner = nullptr;          ///< required, not owned
  CaseScheduler* scheduler = nullptr;    ///< null: every case in order
  StudyObserver* observer = nullptr;     ///< optional
  const std::atomic<bool>* stop = nullptr;  ///< optional (SIGINT): stop after the current case
};

/// Creates or checks the study folder. Without resume the folder must not
/// hold a study yet; with resume every existing case folder's case.json must
/// equal its case's spec now, else std::invalid_argument naming the cases and
/// what changed. Writes study.json. Call once (on one rank) before running.
void PrepareStudyFolder(const Study& study, const std::filesystem::path& out, bool resume);

/// Whether cases/<id>/done exists.
bool CaseFinished(const std::filesystem::path& out, const StudyCase& c);

struct StudyRunStats {
  int ran = 0, failed = 0, skipped = 0;
  bool stopped = false;
};

/// Runs the cases the scheduler hands out, skipping finished ones; a case
/// that throws is recorded as failed (result.json holds the error) and the
/// study goes on. Throws std::invalid_argument without a runner.
StudyRunStats RunStudyCases(const Study& study, const StudyRunOptions& options);

/// Reads cases/<id>/result.json and front.csv of a finished case (the
/// objective and gain columns by name).
CaseOutcome ReadCaseOutcome(const std::filesystem::path& out, const StudyCase& c);

/// A 64-bit FNV-1a fingerprint of a case's spec, as 16 hex digits.
std::string SpecFingerprint(const nlohmann::json& spec);

}  // namespace sera::toolbox
