#pragma once
// Per-group statistics of a study over its seeds: summary statistics of each
// indicator per method, pairwise Wilcoxon rank-sum tests between the seeded
// methods with Holm's correction (one family per group and indicator), and
// median attainment fronts.

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/study/study_statistics.h"

namespace sera::toolbox {

struct Study;
struct CaseIndicators;

/// One (group, method, indicator) summary over the method's finished cases.
struct MethodStats {
  int group = 0, method = 0;
  std::string indicator;  ///< hypervolume, igd, knee_<objective>, evaluations
  SampleSummary summary;  ///< summary.n = 0: no finished case
};

/// One Wilcoxon rank-sum test between two methods of a group.
struct PairTest {
  int group = 0, method_a = 0, method_b = 0;
  std::string indicator;  ///< hypervolume (larger better) or igd (smaller better)
  RankSumTest test;
  double p_holm = 1.0;
  std::string verdict;  ///< the better method's label at Holm-adjusted 0.05, or "no difference"
};

struct StudyTables {
  CsvTable summary{{"group", "method", "indicator", "n", "mean", "sd", "median", "q1", "q3", "iqr"}};
  CsvTable tests{{"group", "indicator", "method_a", "method_b", "n_a", "n_b", "u", "p", "exact", "p_holm", "better_at_0.05"}};
  std::vector<MethodStats> stats;
  std::vector<PairTest> pairs;
  /// Median attainment fronts, named <group>__<method>, raw objectives (2 x K).
  std::vector<std::pair<std::string, Eigen::MatrixXd>> attainment;
  std::vector<int> attainment_group, attainment_method;
  /// The pooled front of each group (raw objectives; 0 columns when none).
  std::vector<Eigen::MatrixXd> pooled;
};

/// Computes the tables from the per-case indicators (case order of study).
StudyTables SummarizeGroups(const Study& study, const std::vector<CaseIndicators>& indicators,
                            const std::vector<std::string>& objective_names);

}  // namespace sera::toolbox
