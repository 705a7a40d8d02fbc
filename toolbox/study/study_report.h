#pragma once
// The plots (gnuplot) and report.md of an aggregated study.

#include <filesystem>
#include <string>
#include <vector>

#include "sera/toolbox/study/study_aggregate.h"
#include "sera/toolbox/study/study_summary.h"

namespace sera::toolbox {

/// hypervolume.png (box per group and method), fronts.png (median attainment
/// fronts, pooled front and MPC per group), and hypervolume_vs_<key>.png for
/// the first numeric varied key (when every group shares the study's one
/// reference); skipped with a note when gnuplot is missing.
void WriteStudyPlots(const Study& study, const std::vector<CaseIndicators>& indicators, const StudyTables& tables,
                     const std::filesystem::path& out, AggregateResult& result);

/// report.md: what ran, the method to pick in each group (PickMethods), the
/// study's one hypervolume reference, the indicator table, the tests, the
/// knees, MPC's reference row, the plots and the failed cases.
void WriteStudyReport(const Study& study, const std::vector<CaseIndicators>& indicators, const StudyTables& tables,
                      const std::filesystem::path& out, AggregateResult& result);

}  // namespace sera::toolbox
