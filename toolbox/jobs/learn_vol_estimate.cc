#include "sera/toolbox/jobs/learn_vol_estimate.h"

#include <cmath>
#include <sstream>
#include <string>

#include "sera/models/dynamic_block_stacking.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {
namespace {

using learning::ChangeModelKind;

VolEstimatePoint Point(const std::vector<std::vector<double>>& runs, std::size_t episode, double pe) {
  std::vector<double> values;
  double abs_sum = 0.0, sq_sum = 0.0;
  for (const std::vector<double>& run : runs) {
    const double v = run[episode];
    values.push_back(v);
    abs_sum += std::abs(v - pe);
    sq_sum += (v - pe) * (v - pe);
  }
  const double n = static_cast<double>(values.size());
  return {learning::Summarize(values), abs_sum / n, std::sqrt(sq_sum / n), values.front()};
}

// Figure 3.3: run 0's estimates (as the seed's single run) and the mean
// absolute error over all runs.
std::string EstimateScript(const VolEstimate& e, const std::string& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1400,480 font ',10'\nset output " << GnuplotPath(png) << "\n"
    << "set grid\nset key top right\n";
  for (std::size_t m = 0; m < e.estimators.size(); ++m) {
    g << "$m" << m << " << EOD\n";
    for (std::size_t k = 0; k < e.points[m].size(); ++k) {
      g << k + 1 << " " << FormatDouble(e.points[m][k].run0) << " " << FormatDouble(e.points[m][k].mean_abs_error)
        << "\n";
    }
    g << "EOD\n";
  }
  g << "set multiplot layout 1,2\nset xlabel 'episode'\n";
  for (int col = 0; col < 2; ++col) {
    g << "set title '" << (col == 0 ? "p_e estimate, run 0 (Figure 3.3)" : "mean |estimate - p_e| over the runs")
      << "'\nset ylabel '" << (col == 0 ? "estimate" : "mean absolute error") << "'\n"
      << (col == 0 ? "set yrange [0:1]\n" : "set autoscale y\n") << "plot ";
    for (std::size_t m = 0; m < e.estimators.size(); ++m) {
      g << (m ? ", " : "") << "$m" << m << " using 1:" << col + 2 << " with lines lw 2 title "
        << GnuplotString(e.estimators[m].label);
    }
    if (col == 0) {
      g << ", " << FormatDouble(e.settings.vol.change_probability) << " with lines dt 2 lc 'black' title 'p_e'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

VolEstimate EstimateChangeProbability(const VolEstimateSettings& s) {
  VolEstimate e{s, {{"MLE", ChangeModelKind::kMle, 4}}, {}};
  for (int k : s.replays) e.estimators.push_back({"NN K=" + std::to_string(k), ChangeModelKind::kNeural, k});
  e.estimators.push_back({"Bayes", ChangeModelKind::kBayes, 4});
  const models::DynamicBlockStacking env;
  const auto estimates = learning::RunEstimation(env, e.estimators, s.vol, s.episodes, s.runs, s.seed, s.threads);
  for (const auto& runs : estimates) {
    e.points.emplace_back();
    for (int k = 0; k < s.episodes; ++k) {
      e.points.back().push_back(Point(runs, static_cast<std::size_t>(k), s.vol.change_probability));
    }
  }
  return e;
}

PlotOutcome WriteVolEstimate(const VolEstimate& e, const std::filesystem::path& out) {
  CsvTable table({"estimator", "episode", "runs", "mean", "sd", "mean_abs_error", "rmse", "run0"});
  for (std::size_t m = 0; m < e.estimators.size(); ++m) {
    for (std::size_t k = 0; k < e.points[m].size(); ++k) {
      const VolEstimatePoint& p = e.points[m][k];
      table.AddRow({e.estimators[m].label, std::to_string(k + 1), std::to_string(e.settings.runs),
                    FormatDouble(p.estimate.mean), FormatDouble(p.estimate.sd), FormatDouble(p.mean_abs_error),
                    FormatDouble(p.rmse), FormatDouble(p.run0)});
    }
  }
  table.Write(out / "estimate.csv");
  const std::filesystem::path png = out / "estimate.png";
  return DrawPlot(EstimateScript(e, png.string()), png);
}

}  // namespace sera::toolbox
