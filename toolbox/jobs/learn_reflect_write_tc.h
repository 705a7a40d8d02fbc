#pragma once
// What `sera learn reflect --study tc-survey` writes (toolbox/jobs/
// reflect_tc_survey.h): tc_survey.csv, one row per flight with TC, the crisp
// task label and TC for every (band, ramp) candidate, and
// tc_distribution.png: the distribution of TC over the flights, good and bad
// apart, with TC_th.
//
//   const TcSurveyResult r = RunTcSurvey(s);
//   WriteTcSurveyCsv(r, out);
//   const PlotOutcome plot = WriteTcDistribution(r, out);

#include <filesystem>
#include <string>

#include "sera/toolbox/jobs/plot_outcome.h"
#include "sera/toolbox/jobs/reflect_tc_survey.h"

namespace sera::toolbox {

/// The column name of candidate (band, ramp): "tc_b0.01_r1".
std::string TcCandidateName(double band_m, double ramp);

void WriteTcSurveyCsv(const TcSurveyResult& result, const std::filesystem::path& out_dir);
PlotOutcome WriteTcDistribution(const TcSurveyResult& result, const std::filesystem::path& out_dir);

}  // namespace sera::toolbox
