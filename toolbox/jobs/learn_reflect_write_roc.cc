#include "sera/toolbox/jobs/learn_reflect_write_roc.h"

#include <cmath>
#include <sstream>
#include <string>

#include "sera/learning/necessity_degree.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"

namespace sera::toolbox {

void WriteAlphaRocCsv(const AlphaRocResult& r, const std::filesystem::path& out) {
  std::vector<std::string> header = {"run", "from_kg", "at_kg", "tc", "fails"};
  for (double d : r.settings.cog_change_e_m) header.push_back("alpha_dcq_e_" + FormatDouble(d));
  CsvTable samples(header);
  for (const AlphaSample& x : r.samples) {
    std::vector<std::string> row = {std::to_string(x.run), FormatDouble(x.from_kg), FormatDouble(x.at_kg),
                                    std::isfinite(x.tc) ? FormatDouble(x.tc) : "inf", x.fails ? "1" : "0"};
    for (double d : r.settings.cog_change_e_m) {
      learning::NecessityDegreeParameters p = r.settings.reflection.necessity;
      p.cog_change_e_m = d;
      row.push_back(FormatDouble(learning::NecessityDegree(x.reading, p)));
    }
    samples.AddRow(row);
  }
  samples.Write(out / "alpha_samples.csv");
  CsvTable roc({"dcq_e_m", "alpha_th", "true_positive", "false_positive", "true_negative", "false_negative", "tpr", "fpr"});
  for (const Confusion& c : r.roc) {
    roc.AddRow({FormatDouble(c.cog_change_e_m), FormatDouble(c.alpha_threshold), std::to_string(c.true_positive),
                std::to_string(c.false_positive), std::to_string(c.true_negative), std::to_string(c.false_negative),
                FormatDouble(c.tpr()), FormatDouble(c.fpr())});
  }
  roc.Write(out / "alpha_roc.csv");
}

PlotOutcome WriteAlphaRocPlot(const AlphaRocResult& r, const std::filesystem::path& out) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 700,600 noenhanced\nset output " << GnuplotPath(out / "alpha_roc.png") << "\n";
  std::string plots;
  int k = 0;
  for (double d : r.settings.cog_change_e_m) {
    gp << "$r" << k << " << EOD\n";
    for (const Confusion& c : r.roc) {
      if (c.cog_change_e_m == d) gp << FormatDouble(c.fpr()) << " " << FormatDouble(c.tpr()) << "\n";
    }
    gp << "EOD\n";
    plots += (plots.empty() ? "" : ", ") + std::string("$r") + std::to_string(k) + " u 1:2 w lp pt 7 ps 0.5 t " +
             GnuplotString("dCQ_e " + FormatDouble(d) + " m");
    ++k;
  }
  gp << "$c << EOD\n" << FormatDouble(r.chosen.fpr()) << " " << FormatDouble(r.chosen.tpr()) << "\n"
     << FormatDouble(r.chosen_held_out.fpr()) << " " << FormatDouble(r.chosen_held_out.tpr()) << "\nEOD\n"
     << "set title 'alpha > alpha_th predicting that the current policy fails (calibration runs)'\n"
     << "set xlabel 'false-alarm rate'\nset ylabel 'failures predicted'\nset xrange [-0.02:1.02]\nset yrange [-0.02:1.02]\n"
     << "set grid\nset key bottom right\nplot " << plots
     << ", $c every ::0::0 u 1:2 w p pt 6 ps 2.5 t 'chosen (calibration)', $c every ::1::1 u 1:2 w p pt 4 ps 2.5 "
        "t 'chosen (held-out runs)', x w l dt 3 t 'chance'\n";
  return DrawPlot(gp.str(), out / "alpha_roc.png");
}

}  // namespace sera::toolbox
