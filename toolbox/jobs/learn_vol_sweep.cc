#include "sera/toolbox/jobs/learn_vol_sweep.h"

#include <sstream>
#include <string>

#include "sera/models/dynamic_block_stacking.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/gnuplot.h"
#include "sera/toolbox/io/learn_report.h"

namespace sera::toolbox {
namespace {

using learning::VolForm;

VolSweepPoint Evaluate(std::vector<learning::IndicatorInputs> inputs, double pe, double epsilon, VolForm form,
                       const learning::VolSettings& vol) {
  VolSweepPoint p{pe, epsilon, form, {}, {}, 0.0};
  std::vector<double> gains, costs;
  int learn = 0;
  for (learning::IndicatorInputs& in : inputs) {
    in.change_probability = pe;
    in.epsilon = epsilon;
    const double g = learning::LearningGain(in, form);
    const double c = learning::LearningCost(in, form);
    gains.push_back(g);
    costs.push_back(c);
    learn += learning::DecideToLearn(g, c, vol.safety, vol.net_gain_rule) ? 1 : 0;
  }
  p.gain = learning::Summarize(gains);
  p.cost = learning::Summarize(costs);
  p.decision = static_cast<double>(learn) / static_cast<double>(inputs.size());
  return p;
}

std::vector<VolSweepPoint> Sweep(const VolSweep& sweep, VolSweepAxis axis) {
  const VolSweepSettings& s = sweep.settings;
  const bool against_pe = axis == VolSweepAxis::kChangeProbability;
  std::vector<VolSweepPoint> points;
  for (VolForm f : learning::kAllVolForms) {
    for (double x : VolSweepGrid()) {
      points.push_back(Evaluate(sweep.inputs, against_pe ? x : s.pe, against_pe ? s.vol.learning.epsilon : x, f,
                                s.vol));
    }
  }
  return points;
}

// Figures 3.5 / 3.6: gains, costs and the decision against x, one line per form.
std::string SweepScript(const std::vector<VolSweepPoint>& points, bool against_pe, const std::string& title,
                        const std::string& png) {
  std::ostringstream g;
  g << "set terminal pngcairo size 1500,420 font ',10'\nset output " << GnuplotPath(png) << "\n"
    << "set grid\nset key top left\n";
  for (VolForm f : learning::kAllVolForms) {
    g << "$" << learning::VolFormName(f) << " << EOD\n";
    for (const VolSweepPoint& p : points) {
      if (p.form != f) continue;
      g << FormatDouble(against_pe ? p.pe : p.epsilon) << " " << FormatDouble(p.gain.mean) << " "
        << FormatDouble(p.cost.mean) << " " << FormatDouble(p.decision) << "\n";
    }
    g << "EOD\n";
  }
  const std::string x = against_pe ? "environment change probability p_e" : "exploration rate epsilon";
  g << "set multiplot layout 1,3 title " << GnuplotString(title) << "\nset xlabel " << GnuplotString(x)
    << "\nset xrange [0:1]\n";
  const char* what[] = {"learning gain I_G", "learning cost I_C", "decision (1 = learn)"};
  for (int col = 0; col < 3; ++col) {
    g << "set ylabel '" << what[col] << "'\n";
    g << (col == 2 ? "set yrange [-0.1:1.1]\nset offsets 0, 0, 0, 0\n"
                   : "set autoscale y\nset offsets 0, 0, graph 0.05, graph 0.05\n")
      << "plot ";
    int i = 0;
    for (VolForm f : learning::kAllVolForms) {
      g << (i++ ? ", " : "") << "$" << learning::VolFormName(f) << " using 1:" << col + 2
        << " with linespoints title '" << learning::VolFormName(f) << "'";
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  return g.str();
}

}  // namespace

std::vector<double> VolSweepGrid() {
  std::vector<double> g;
  for (int i = 0; i <= 10; ++i) g.push_back(i / 10.0);
  return g;
}

VolSweep SweepVolIndicators(const VolSweepSettings& s) {
  const models::DynamicBlockStacking env;
  // The policy is learned with the default ε 0.1; --epsilon and the grid set
  // only the ε of the cost indicator, the exploration the robot would learn with.
  learning::VolSettings learn_settings = s.vol;
  learn_settings.learning.epsilon = 0.1;
  VolSweep sweep{s, learning::InitialPolicyIndicatorInputs(env, learn_settings, s.runs, s.seed, s.threads), {}, {}};
  sweep.against_pe = Sweep(sweep, VolSweepAxis::kChangeProbability);
  sweep.against_epsilon = Sweep(sweep, VolSweepAxis::kEpsilon);
  return sweep;
}

PlotOutcome WriteVolSweepPlot(const VolSweep& sweep, VolSweepAxis axis, const std::filesystem::path& out) {
  const bool against_pe = axis == VolSweepAxis::kChangeProbability;
  const std::filesystem::path png = out / (against_pe ? "sweep_pe.png" : "sweep_epsilon.png");
  const std::string title = against_pe ? "Figure 3.5: epsilon " + FormatFixed(sweep.settings.vol.learning.epsilon, 2)
                                       : "Figure 3.6: p_e " + FormatFixed(sweep.settings.pe, 2);
  return DrawPlot(SweepScript(sweep.points(axis), against_pe, title, png.string()), png);
}

void WriteVolSweepCsv(const VolSweep& sweep, const std::filesystem::path& out) {
  CsvTable table({"sweep", "pe", "epsilon", "form", "runs", "gain_mean", "gain_sd", "cost_mean", "cost_sd",
                  "net_mean", "decision_share"});
  for (VolSweepAxis axis : kAllVolSweepAxes) {
    const std::string name = axis == VolSweepAxis::kChangeProbability ? "pe" : "epsilon";
    for (const VolSweepPoint& p : sweep.points(axis)) {
      table.AddRow({name, FormatDouble(p.pe), FormatDouble(p.epsilon), std::string(learning::VolFormName(p.form)),
                    std::to_string(sweep.settings.runs), FormatDouble(p.gain.mean), FormatDouble(p.gain.sd),
                    FormatDouble(p.cost.mean), FormatDouble(p.cost.sd), FormatDouble(p.gain.mean + p.cost.mean),
                    FormatDouble(p.decision)});
    }
  }
  table.Write(out / "sweep.csv");
}

}  // namespace sera::toolbox
