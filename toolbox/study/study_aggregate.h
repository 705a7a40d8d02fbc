#pragma once
// Aggregation of a finished (or partly finished) study folder into tables,
// statistics, plots and a report. Reads only the case folders, so a serial
// run, an MPI run and a resumed run give the same files (wall times aside).
//
// Indicators per case on one scale for the whole study: objectives are
// normalised by the ideal and nadir points over every group's pooled front
// (a group = one setting of the varied keys; its pooled front = the
// non-dominated union of its tuning cases' fronts; MPC is a reference row
// and not pooled), so that hypervolume against the reference point 1.1 in
// every normalised objective compares methods and seeds within a group and
// groups with each other (a trend across groups can be read); IGD is measured
// against the case's own group's pooled front (Zitzler et al. 2003; the
// reference rule of jMetal's and PlatEMO's experiment labs, over the study).
//
//   AggregateStudy(study, "runs/arm_lengths");   // study.csv, summary.csv, tests.csv, ..., report.md

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sera/toolbox/study/study_file.h"
#include "sera/toolbox/study/study_runner.h"

namespace sera::toolbox {

/// The indicators of one case (NaN where not available: a failed case, a
/// group without a pooled front).
struct CaseIndicators {
  bool finished = false;
  CaseOutcome outcome;
  double hypervolume = 0.0, igd = 0.0;
  Eigen::VectorXd knee;  ///< raw objectives of the front's knee (empty: no front)
};

/// Normalises points (m x K) to (f - ideal) / (nadir - ideal); an axis with
/// nadir == ideal is scaled by 1.
Eigen::MatrixXd NormalizeObjectives(const Eigen::MatrixXd& points, const Eigen::VectorXd& ideal,
                                    const Eigen::VectorXd& nadir);

/// The non-dominated union of fronts (m x K each, K may be 0).
Eigen::MatrixXd PooledFront(const std::vector<Eigen::MatrixXd>& fronts);

/// The one normalisation of a study's objectives: the ideal and nadir points
/// (raw objectives) over the pooled fronts of every group that tunes these
/// objectives (all groups, unless the study varies tuning.objectives).
struct StudyReference {
  std::vector<std::string> objectives;
  Eigen::VectorXd ideal, nadir;
  /// The hypervolume reference point in raw objectives: 1.1 in every
  /// normalised objective, ideal + 1.1 (nadir - ideal).
  Eigen::VectorXd Point() const;
};

/// One StudyReference per set of objectives the groups tune (one for almost
/// every study), from the finished tuning cases; none where no group has a
/// pooled front.
std::vector<StudyReference> StudyReferences(const Study& study, const std::vector<CaseIndicators>& indicators);

/// Indicators of every case of the study (finished or not), in case order.
std::vector<CaseIndicators> ComputeIndicators(const Study& study, const std::filesystem::path& out);

/// What AggregateStudy wrote.
struct AggregateResult {
  int finished = 0, failed = 0, missing = 0;
  std::vector<std::string> files;  ///< relative to out
  std::vector<std::string> notes;  ///< plots skipped and why
};

/// Writes study.csv, summary.csv, tests.csv, attainment/*.csv, the plots and
/// report.md into out. Cases not finished yet are listed as missing.
AggregateResult AggregateStudy(const Study& study, const std::filesystem::path& out);

}  // namespace sera::toolbox
