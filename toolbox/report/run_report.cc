#include "sera/toolbox/report/run_report.h"

// Dispatch on the folder's files, the checks every kind shares, and the
// pages of compare, study, analysis and validation folders (a tune's page is
// in tune_report.cc).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "sera/version.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/report/report_html.h"
#include "sera/toolbox/report/report_internal.h"

namespace sera::toolbox {
namespace report_detail {

std::string PathText(const std::filesystem::path& p) { return p.string(); }

std::string ReadRequiredFile(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument("'" + path.string() + "' does not exist");
  return ReadInputFile(path, "");
}

nlohmann::json ReadRequiredJson(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument("'" + path.string() + "' does not exist");
  return ReadJsonFile(path);
}

FrontTable ReadCheckedCsv(const std::filesystem::path& path, const std::vector<std::string>& required_columns) {
  if (!std::filesystem::exists(path)) throw std::invalid_argument("'" + path.string() + "' does not exist");
  FrontTable t = ReadFrontTable(path.string());
  if (t.header.empty() || (t.header.size() == 1 && t.header[0].empty()))
    throw std::invalid_argument("'" + path.string() + "': no header line");
  for (const auto& c : required_columns)
    if (t.Column(c) < 0) throw std::invalid_argument("'" + path.string() + "': no column '" + c + "'");
  return t;
}

void CheckNumbers(const FrontTable& t, const std::vector<std::string>& columns, bool allow_empty) {
  for (const auto& c : columns) {
    if (t.Column(c) < 0) continue;
    for (int r = 0; r < t.num_rows(); ++r) {
      const std::string& cell = t.Cell(r, c);
      if (cell.empty()) {
        if (allow_empty) continue;
        throw std::invalid_argument("'" + t.path + "': line " + std::to_string(r + 2) + ", column '" + c +
                                    "': expected a number, got an empty cell");
      }
      char* end = nullptr;
      std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0')
        throw std::invalid_argument("'" + t.path + "': line " + std::to_string(r + 2) + ", column '" + c +
                                    "': expected a number, got '" + cell + "'");
    }
  }
}

nlohmann::json CsvJson(const FrontTable& t) {
  return {{"columns", t.header}, {"rows", t.rows}};
}

void AddImage(nlohmann::json& images, const std::filesystem::path& png, std::ostream& warnings) {
  if (!std::filesystem::is_regular_file(png)) return;
  const auto size = std::filesystem::file_size(png);
  if (size > kMaxInlineImageBytes) {
    warnings << "sera report: warning: '" << png.string() << "' (" << size << " bytes) is too large to inline; left out\n";
    return;
  }
  const std::string bytes = ReadWholeFile(png);
  if (bytes.size() < 8 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) {
    warnings << "sera report: warning: '" << png.string() << "' is not a PNG; left out\n";
    return;
  }
  images[png.filename().string()] = "data:image/png;base64," + Base64(bytes);
}

nlohmann::json Meta(const std::filesystem::path& dir, const std::string& title, const std::string& command,
                    const RunReportSettings& settings) {
  const std::time_t now = std::time(nullptr);
  char written[32];
  std::strftime(written, sizeof written, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  nlohmann::json meta = {{"title", title}, {"run_dir", dir.string()}, {"command", command},
                         {"version", SERA_VERSION}, {"written", written}, {"notes", nlohmann::json::array()}};
  if (!settings.command_line.empty()) meta["report_command"] = settings.command_line;
  return meta;
}

double Decimate(double v) {
  if (!std::isfinite(v)) return v;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return std::strtod(buf, nullptr);
}

}  // namespace report_detail

namespace {
using namespace report_detail;

std::string ConfigText(const std::filesystem::path& dir) {
  const auto p = dir / "config.yaml";
  return std::filesystem::is_regular_file(p) ? ReadInputFile(p, "") : std::string();
}

// compare_plot.dat: per method "# name", then "t eta_1..eta_n x y x_ref y_ref"
// (degrees, m), the blocks separated by blank lines.
nlohmann::json ComparePaths(const std::filesystem::path& file, int max_samples) {
  nlohmann::json out = nlohmann::json::array();
  if (!std::filesystem::is_regular_file(file)) return out;
  std::istringstream in(ReadInputFile(file, ""));
  struct Block { std::string name; std::vector<std::vector<double>> rows; };
  std::vector<Block> blocks;
  int line_number = 0;
  size_t width = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    if (line.empty()) continue;
    if (line[0] == '#') {
      blocks.push_back({line.size() > 2 ? line.substr(2) : "", {}});
      continue;
    }
    if (blocks.empty()) throw std::invalid_argument("'" + file.string() + "': line " + std::to_string(line_number) + ": data before a '# method' line");
    std::istringstream cells(line);
    std::vector<double> row;
    for (std::string cell; cells >> cell;) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0')
        throw std::invalid_argument("'" + file.string() + "': line " + std::to_string(line_number) + ": '" + cell + "' is not a number");
      row.push_back(v);
    }
    if (width == 0) width = row.size();
    if (row.size() != width || width < 6)
      throw std::invalid_argument("'" + file.string() + "': line " + std::to_string(line_number) + " has " +
                                  std::to_string(row.size()) + " numbers, expected " + std::to_string(std::max<size_t>(width, 6)));
    blocks.back().rows.push_back(std::move(row));
  }
  const int links = static_cast<int>(width) - 5;
  for (const Block& b : blocks) {
    const int n = static_cast<int>(b.rows.size());
    const int step = std::max(1, (n + max_samples - 1) / std::max(1, max_samples));
    nlohmann::json t = nlohmann::json::array(), x = t, y = t, rx = t, ry = t, joints = nlohmann::json::array();
    for (int j = 0; j < links; ++j) joints.push_back(nlohmann::json::array());
    for (int k = 0; k < n; k += step) {
      const auto& r = b.rows[k];
      t.push_back(Decimate(r[0]));
      for (int j = 0; j < links; ++j) joints[j].push_back(Decimate(r[1 + j]));
      x.push_back(Decimate(r[1 + links]));
      y.push_back(Decimate(r[2 + links]));
      rx.push_back(Decimate(r[3 + links]));
      ry.push_back(Decimate(r[4 + links]));
    }
    out.push_back({{"name", b.name}, {"t", t}, {"links", joints}, {"x", x}, {"y", y}, {"rx", rx}, {"ry", ry}});
  }
  return out;
}


// sera compare's verdict as the page shows it: one line per criterion
// (its text), or the verdict as it is when it has no criteria.
nlohmann::json CompareVerdictText(const nlohmann::json& verdict) {
  if (!verdict.is_object() || !verdict.contains("criteria") || !verdict["criteria"].is_array()) return verdict;
  std::string text;
  for (const auto& c : verdict["criteria"])
    if (c.is_object() && c.contains("text") && c["text"].is_string()) text += (text.empty() ? "" : " ") + c["text"].get<std::string>() + ".";
  return text;
}

// A report of `kind` whose page shows `data`.
RunReport PageOf(const std::string& kind, const nlohmann::json& data) {
  RunReport r;
  r.kind = kind;
  r.html = ReportPageHtml(data["meta"]["title"], data);
  return r;
}

RunReport CompareReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings) {
  const nlohmann::json compare = ReadRequiredJson(dir / "compare.json");
  if (!compare.contains("methods") || !compare["methods"].is_object())
    throw std::invalid_argument("'" + (dir / "compare.json").string() + "': no object 'methods'");
  const FrontTable table = ReadCheckedCsv(dir / "compare.csv", {"method"});
  std::vector<std::string> numeric;
  for (const auto& c : table.header)
    if (c != "method" && c != "status") numeric.push_back(c);
  CheckNumbers(table, numeric, true);
  nlohmann::json methods = nlohmann::json::array();
  for (const auto& [name, entry] : compare["methods"].items()) methods.push_back(name);
  nlohmann::json data;
  data["kind"] = "compare";
  data["meta"] = Meta(dir, "sera compare: " + dir.filename().string(), "compare", settings);
  data["meta"]["config_yaml"] = ConfigText(dir);
  if (compare.contains("config") && compare["config"].is_string())
    data["meta"]["notes"].push_back("configuration: " + compare["config"].get<std::string>());
  nlohmann::json c;
  c["table"] = CsvJson(table);
  c["methods"] = methods;
  c["budget"] = compare.value("budget_simulations", nlohmann::json());
  if (compare.contains("verdict")) c["verdict"] = CompareVerdictText(compare["verdict"]);
  c["note"] = compare.value("note", std::string());
  c["traj"] = ComparePaths(dir / "compare_plot.dat", settings.max_samples);
  data["compare"] = c;
  nlohmann::json images = nlohmann::json::object();
  for (const char* png : {"links.png", "trajectory.png", "bars.png"}) AddImage(images, dir / png, warnings);
  if (!images.empty()) data["images"] = images;
  return PageOf("compare", data);
}

// The objectives of a study: the columns of its fronts that are not gains.
std::vector<std::string> StudyObjectives(const nlohmann::json& study) {
  std::vector<std::string> names;
  for (const char* key : {"objectives"}) {
    if (study.contains(key) && study[key].is_array())
      for (const auto& o : study[key])
        if (o.is_string()) names.push_back(o.get<std::string>());
  }
  return names;
}

RunReport StudyReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings) {
  const nlohmann::json study = ReadRequiredJson(dir / "study.json");
  const FrontTable cases = ReadCheckedCsv(dir / "study.csv", {"case", "method"});
  CheckNumbers(cases, {"hypervolume", "igd", "front_size"}, true);
  nlohmann::json S;
  S["cases"] = CsvJson(cases);
  const auto md = dir / "report.md";
  S["report_md"] = std::filesystem::is_regular_file(md) ? ReadInputFile(md, "") : std::string();
  std::vector<std::string> objectives = StudyObjectives(study);
  // Each case's front.csv, for the click from a case to its front and gains.
  nlohmann::json fronts = nlohmann::json::object();
  const int case_column = cases.Column("case");
  for (int r = 0; r < cases.num_rows(); ++r) {
    const std::string& id = cases.rows[r][case_column];
    if (id.find('/') != std::string::npos || id == ".." || id.empty())
      throw std::invalid_argument("'" + cases.path + "': line " + std::to_string(r + 2) + ": '" + id + "' is not a case id");
    const auto front = dir / "cases" / id / "front.csv";
    if (!std::filesystem::is_regular_file(front)) continue;
    const FrontTable f = ReadCheckedCsv(front, {});
    std::vector<std::string> numeric;
    for (const auto& c : f.header) numeric.push_back(c);
    CheckNumbers(f, numeric, true);
    if (objectives.empty()) {
      // The objectives are the columns after the last gain (kd_*).
      int last_gain = -1;
      for (size_t i = 0; i < f.header.size(); ++i)
        if (f.header[i].rfind("kd_", 0) == 0) last_gain = static_cast<int>(i);
      for (size_t i = last_gain + 1; i < f.header.size(); ++i) objectives.push_back(f.header[i]);
    }
    fronts[id] = CsvJson(f);
  }
  S["case_fronts"] = fronts;
  // attainment/<group>__<method>.csv: the median attainment fronts.
  nlohmann::json attainment = nlohmann::json::array();
  const auto att = dir / "attainment";
  if (std::filesystem::is_directory(att)) {
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(att))
      if (e.path().extension() == ".csv") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const FrontTable a = ReadCheckedCsv(file, {});
      CheckNumbers(a, a.header, false);
      const std::string stem = file.stem().string();
      const auto cut = stem.rfind("__");
      nlohmann::json points = nlohmann::json::array();
      if (a.header.size() >= 2)
        for (int r = 0; r < a.num_rows(); ++r) points.push_back({*a.Number(r, a.header[0]), *a.Number(r, a.header[1])});
      if (objectives.empty() && a.header.size() >= 2) objectives = {a.header[0], a.header[1]};
      attainment.push_back({{"group", cut == std::string::npos ? stem : stem.substr(0, cut)},
                            {"method", cut == std::string::npos ? std::string() : stem.substr(cut + 2)},
                            {"points", points}});
    }
  }
  S["attainment"] = attainment;
  S["objectives"] = objectives;
  // The MPC is a reference row (one controller, not a front): not boxed.
  nlohmann::json reference_methods = nlohmann::json::array();
  if (study.contains("methods") && study["methods"].is_array())
    for (const auto& m : study["methods"])
      if (m.is_object() && m.value("kind", std::string()) == "mpc" && m.contains("label") && m["label"].is_string())
        reference_methods.push_back(m["label"]);
  S["reference_methods"] = reference_methods;
  nlohmann::json data;
  data["kind"] = "study";
  const std::string name = study.contains("name") && study["name"].is_string() ? study["name"].get<std::string>()
                                                                                 : dir.filename().string();
  data["meta"] = Meta(dir, "sera study: " + name, "study", settings);
  data["study"] = S;
  nlohmann::json images = nlohmann::json::object();
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".png") AddImage(images, e.path(), warnings);
  if (!images.empty()) data["images"] = images;
  return PageOf("study", data);
}

RunReport AnalysisReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings) {
  const nlohmann::json analysis = ReadAnalysisJson(dir / "analysis.json");
  nlohmann::json data;
  data["kind"] = "analysis";
  data["meta"] = Meta(dir, "sera analyze: " + dir.filename().string(), "analyze", settings);
  data["meta"]["config_yaml"] = ConfigText(dir);
  data["analysis"] = analysis;
  nlohmann::json images = nlohmann::json::object();
  AddImage(images, dir / "analysis.png", warnings);
  if (!images.empty()) data["images"] = images;
  return PageOf("analysis", data);
}

RunReport ValidationReport(const std::filesystem::path& dir, const RunReportSettings& settings, std::ostream& warnings) {
  const FrontTable v = ReadValidationCsv(dir / "validation.csv");
  nlohmann::json data;
  data["kind"] = "validation";
  data["meta"] = Meta(dir, "sera validate: " + dir.filename().string(), "validate", settings);
  data["meta"]["config_yaml"] = ConfigText(dir);
  data["validation"] = CsvJson(v);
  nlohmann::json images = nlohmann::json::object();
  AddImage(images, dir / "validation.png", warnings);
  if (!images.empty()) data["images"] = images;
  return PageOf("validation", data);
}

// What summary.json (or a manifest) says wrote the folder, "" when none.
std::string CommandOf(const std::filesystem::path& dir) {
  for (const char* name : {"summary.json", "manifest.json"}) {
    const auto p = dir / name;
    if (!std::filesystem::is_regular_file(p)) continue;
    const nlohmann::json j = ReadJsonFile(p);
    if (j.is_object() && j.contains("command") && j["command"].is_string()) return j["command"].get<std::string>();
  }
  return "";
}

}  // namespace

namespace report_detail {

nlohmann::json ReadAnalysisJson(const std::filesystem::path& path) {
  const nlohmann::json a = ReadRequiredJson(path);
  const std::string where = "'" + path.string() + "'";
  if (!a.is_object()) throw std::invalid_argument(where + ": expected a JSON object");
  if (a.contains("closed_loop_stable") && !a["closed_loop_stable"].is_boolean())
    throw std::invalid_argument(where + ": 'closed_loop_stable' is not true or false");
  if (a.contains("spectral_radius") && !a["spectral_radius"].is_number() && !a["spectral_radius"].is_null())
    throw std::invalid_argument(where + ": 'spectral_radius' is not a number");
  if (a.contains("loops")) {
    if (!a["loops"].is_array()) throw std::invalid_argument(where + ": 'loops' is not a list");
    for (size_t i = 0; i < a["loops"].size(); ++i) {
      const auto& l = a["loops"][i];
      if (!l.is_object()) throw std::invalid_argument(where + ": loops[" + std::to_string(i) + "] is not an object");
      for (const char* k : {"gain_margin_db", "phase_margin_deg", "delay_margin_s", "disk_margin", "crossover_rad_s"})
        if (l.contains(k) && !l[k].is_number() && !l[k].is_null())
          throw std::invalid_argument(where + ": loops[" + std::to_string(i) + "]." + k + " is not a number");
    }
  }
  return a;
}

FrontTable ReadValidationCsv(const std::filesystem::path& path) {
  FrontTable v = ReadCheckedCsv(path, {"row", "scenario", "meets_hard_goals", "within_rotor_limits"});
  // sera validate's true/false columns; every other column but the scenario is a number.
  const std::vector<std::string> flags = {"diverged", "meets_hard_goals", "within_rotor_limits"};
  std::vector<std::string> numeric;
  for (const auto& c : v.header)
    if (c != "scenario" && std::find(flags.begin(), flags.end(), c) == flags.end()) numeric.push_back(c);
  CheckNumbers(v, numeric, true);
  for (const std::string& c : flags) {
    if (v.Column(c) < 0) continue;  // diverged: written by sera validate, optional here
    for (int r = 0; r < v.num_rows(); ++r) {
      const std::string& cell = v.Cell(r, c);
      if (cell != "true" && cell != "false" && !cell.empty())
        throw std::invalid_argument("'" + v.path + "': line " + std::to_string(r + 2) + ", column '" + c +
                                    "': expected true or false, got '" + cell + "'");
    }
  }
  return v;
}

}  // namespace report_detail

RunReport BuildRunReport(const std::filesystem::path& run_dir, const RunReportSettings& settings, std::ostream& warnings) {
  if (!std::filesystem::is_directory(run_dir))
    throw std::invalid_argument("RUN_DIR: '" + run_dir.string() + "' is not a folder");
  if (settings.max_samples < 10) throw std::invalid_argument("max_samples: expected at least 10, got " + std::to_string(settings.max_samples));
  const std::string command = CommandOf(run_dir);
  RunReport r;
  auto has = [&](const char* name) { return std::filesystem::exists(run_dir / name); };
  if (command == "tune") {
    r = TuneReport(run_dir, settings, warnings, "");
  } else if (has("case.json")) {
    if (!std::filesystem::is_directory(run_dir / "tune"))
      throw std::invalid_argument("'" + run_dir.string() + "': a study case without a tune/ folder (an MPC, sweep, "
                                  "failed or unfinished case); report its study folder instead");
    r = TuneReport(run_dir / "tune", settings, warnings, "study case " + run_dir.filename().string());
  } else if (command == "analyze" || (command.empty() && has("analysis.json"))) {
    r = AnalysisReport(run_dir, settings, warnings);
  } else if (command == "validate" || (command.empty() && has("validation.csv"))) {
    r = ValidationReport(run_dir, settings, warnings);
  } else if (has("compare.json")) {
    r = CompareReport(run_dir, settings, warnings);
  } else if (has("study.json")) {
    r = StudyReport(run_dir, settings, warnings);
  } else {
    throw std::invalid_argument("RUN_DIR: '" + run_dir.string() + "' is not a folder sera report knows" +
                                (command.empty() ? std::string() : " (its summary.json names the command '" + command + "')") +
                                ": expected a tune (summary.json), a study case (case.json), compare.json, study.json, "
                                "analysis.json or validation.csv");
  }
  r.run_dir = run_dir;
  return r;
}

std::filesystem::path DefaultReportPath(const std::filesystem::path& run_dir) { return run_dir / "report.html"; }

void WriteRunReport(const RunReport& report, const std::filesystem::path& out) { ReplaceFileAtomically(out, report.html); }

}  // namespace sera::toolbox
