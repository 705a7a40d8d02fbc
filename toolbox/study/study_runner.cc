#include "sera/toolbox/study/study_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sera/toolbox/config/resolved_config.h"
#include "sera/toolbox/io/atomic_file.h"
#include "sera/toolbox/io/checkpoint.h"
#include "sera/toolbox/io/run_folder.h"
#include "sera/toolbox/io/csv_table.h"
#include "sera/toolbox/io/solver_json.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

fs::path CaseDir(const fs::path& out, const StudyCase& c) { return out / "cases" / c.id; }

// What changed between two specs, via the checkpoints' fingerprint diff
// ("/method/generations: was 1, now 2"), long values cut.
std::string SpecDifference(const nlohmann::json& before, const nlohmann::json& now) {
  std::string d;
  for (std::string change : FingerprintDifferences(before, now)) {
    if (change.size() > 160) change = change.substr(0, 157) + "...";
    d += (d.empty() ? "" : "; ") + change;
  }
  return d.empty() ? "its spec" : d;
}

// front.csv: per front point its gains (named as pareto.csv names them)
// and its objectives; returns the text written.
std::string WriteFront(const fs::path& path, const CaseOutcome& o) {
  if (o.objective_names.empty()) {  // a failed case has no front
    ReplaceFileAtomically(path, "");
    return "";
  }
  if (!o.gain_names.empty() && (o.front_gains.rows() != static_cast<int>(o.gain_names.size()) ||
                                o.front_gains.cols() != o.front.cols()))
    throw std::logic_error("case outcome: front_gains is not gains x front points");
  std::vector<std::string> header = o.gain_names;
  header.insert(header.end(), o.objective_names.begin(), o.objective_names.end());
  CsvTable table(header);
  for (int k = 0; k < o.front.cols(); ++k) {
    std::vector<double> row;
    for (int i = 0; i < static_cast<int>(o.gain_names.size()); ++i) row.push_back(o.front_gains(i, k));
    for (int i = 0; i < o.front.rows(); ++i) row.push_back(o.front(i, k));
    table.AddRow(row);
  }
  const std::string text = table.ToString();
  ReplaceFileAtomically(path, text);
  return text;
}

// The columns `names` of a case's front.csv, one row of the result per name:
// every cell a finite number.
Eigen::MatrixXd ReadFrontColumns(const CsvData& csv, const fs::path& path, const std::vector<std::string>& names) {
  Eigen::MatrixXd f(names.size(), csv.rows.size());
  for (size_t i = 0; i < names.size(); ++i) {
    const auto at = std::find(csv.header.begin(), csv.header.end(), names[i]);
    if (at == csv.header.end()) throw std::invalid_argument(path.string() + ": no column '" + names[i] + "'");
    const size_t column = at - csv.header.begin();
    for (size_t r = 0; r < csv.rows.size(); ++r) {
      const auto v = ParseCsvNumber(csv.rows[r][column]);
      if (!v)
        throw std::invalid_argument(path.string() + ":" + std::to_string(csv.row_lines[r]) + ": column '" + names[i] +
                                    "' is not a finite number ('" + csv.rows[r][column] + "')");
      f(i, r) = *v;
    }
  }
  return f;
}

void RecordOutcome(const fs::path& dir, const StudyCase& c, const CaseOutcome& o) {
  const std::string front_csv = WriteFront(dir / "front.csv", o);
  nlohmann::json j{{"id", c.id},
                   {"status", o.status},
                   {"error", o.error},
                   {"objectives", o.objective_names},
                   {"gains", o.gain_names},
                   {"front_size", o.front.cols()},
                   {"evaluations", o.evaluations},
                   {"diverged", o.diverged},
                   {"wall_time_s", o.wall_time_s},
                   {"resumed", o.resumed},
                   {"details", o.details}};
  // sera simulate --run refuses a case whose files changed since, as a tune folder's.
  j["digests"] = {{"config.yaml", FileDigest(ReadWholeFile(dir / "config.yaml"))}, {"front.csv", FileDigest(front_csv)}};
  WriteJsonFile(dir / "result.json", j);
  // Last: the case counts as finished only once its results are whole.
  ReplaceFileAtomically(dir / "done", SpecFingerprint(c.spec) + "\n");
}

// config.yaml: the case's configuration resolved (arm overrides applied, every
// default filled in), so that the folder alone flies its front's gains.
std::string CaseConfigYaml(const Study& study, const StudyCase& c) {
  return "# sera study " + study.name + ", case " + c.id +
         ": its resolved configuration (the study's configuration text with the arm overrides " +
         c.spec["arm_overrides"].dump() + " applied)\n" + ResolvedConfigYaml(c.config);
}

}  // namespace

std::string SpecFingerprint(const nlohmann::json& spec) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : spec.dump()) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool CaseFinished(const fs::path& out, const StudyCase& c) { return fs::exists(CaseDir(out, c) / "done"); }

void PrepareStudyFolder(const Study& study, const fs::path& out, bool resume) {
  const bool has_study = fs::exists(out / "study.json") || fs::exists(out / "cases");
  if (has_study && !resume)
    throw std::invalid_argument("--out: '" + out.string() + "' already holds a study; continue it with --resume or choose another folder");
  // A folder of the user's own files is never written into: report.md or
  // study.csv there would be replaced.
  if (!has_study && HoldsFiles(out))
    throw std::invalid_argument("--out: folder '" + out.string() +
                                "' holds files that are not a sera study; choose another folder (a study writes only "
                                "into a new or empty one, or continues its own with --resume)");
  if (resume && fs::exists(out / "study.json")) {
    const nlohmann::json stored = ReadJsonFile(out / "study.json");  // refuses a damaged file, naming it
    if (!stored.is_object() || stored.value("name", std::string()) != study.name)
      throw std::invalid_argument("--resume: '" + (out / "study.json").string() + "' is not the record of study '" +
                                  study.name + "'; choose another --out or restore the file");
  }
  if (resume && fs::exists(out / "cases")) {
    std::string refused;
    int count = 0;
    for (const auto& c : study.cases) {
      const fs::path spec_path = CaseDir(out, c) / "case.json";
      if (!fs::exists(spec_path)) continue;
      nlohmann::json before;
      try {
        before = nlohmann::json::parse(ReadWholeFile(spec_path));
      } catch (const nlohmann::json::exception&) {
        before = nlohmann::json::object();
      }
      const nlohmann::json before_spec = before.value("spec", nlohmann::json::object());
      if (before_spec == c.spec) continue;
      if (++count <= 5) refused += "\n  " + c.id + ": " + SpecDifference(before_spec, c.spec);
    }
    if (count)
      throw std::invalid_argument("--resume: the study file changed for " + std::to_string(count) +
                                  " case(s) already started; refusing to mix results:" + refused +
                                  (count > 5 ? "\n  ..." : "") +
                                  "\nrestore the study file, or move those case folders away to rerun them");
  }
  fs::create_directories(out / "cases");
  nlohmann::json j{{"name", study.name}, {"source", study.source}, {"varied_keys", study.varied_keys}};
  for (const auto& m : study.methods) j["methods"].push_back(m.Json());
  j["seeds"] = study.seeds;
  for (const auto& g : study.groups) j["groups"].push_back(g.id);
  for (const auto& c : study.cases) j["cases"].push_back(c.id);
  WriteJsonFile(out / "study.json", j);
}

StudyRunStats RunStudyCases(const Study& study, const StudyRunOptions& options) {
  if (!options.runner) throw std::invalid_argument("RunStudyCases: no case runner");
  CountingScheduler counting(static_cast<int>(study.cases.size()));
  CaseScheduler& scheduler = options.scheduler ? *options.scheduler : counting;
  StudyRunStats stats;
  const auto start = Clock::now();
  double run_seconds = 0;
  while (true) {
    if (options.stop && options.stop->load()) {
      stats.stopped = true;
      break;
    }
    const std::optional<int> next = scheduler.Next();
    if (!next) break;
    const StudyCase& c = study.cases.at(*next);
    const fs::path dir = CaseDir(options.out, c);
    if (fs::exists(dir / "done")) {
      ++stats.skipped;
      continue;
    }
    fs::create_directories(dir);
    WriteJsonFile(dir / "case.json", {{"id", c.id}, {"spec", c.spec}});
    ReplaceFileAtomically(dir / "config.yaml", CaseConfigYaml(study, c));
    const auto case_start = Clock::now();
    CaseOutcome outcome;
    try {
      outcome = options.runner->Run(study, c, dir, options.threads, options.stop);
    } catch (const std::exception& e) {
      outcome = CaseOutcome{};
      outcome.status = "failed";
      outcome.error = e.what();
      outcome.wall_time_s = std::chrono::duration<double>(Clock::now() - case_start).count();
    }
    if (outcome.status == "interrupted") {  // stopped mid-case: its checkpoint stays, no marker
      stats.stopped = true;
      break;
    }
    RecordOutcome(dir, c, outcome);
    ++stats.ran;
    if (outcome.status != "ok") ++stats.failed;
    run_seconds += std::chrono::duration<double>(Clock::now() - case_start).count();
    if (options.observer) {
      StudyProgress p;
      p.finished = stats.ran;
      p.failed = stats.failed;
      p.skipped = stats.skipped;
      p.remaining = scheduler.Remaining();
      p.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
      p.eta_s = run_seconds / stats.ran * p.remaining / std::max(1, scheduler.Workers());
      options.observer->OnCaseFinished(c, outcome, p);
    }
  }
  return stats;
}

namespace {

CaseOutcome ReadStoredOutcome(const fs::path& dir) {
  const nlohmann::json j = ReadJsonFile(dir / "result.json");
  CaseOutcome o;
  o.status = j.at("status").get<std::string>();
  o.error = j.at("error").get<std::string>();
  o.objective_names = j.at("objectives").get<std::vector<std::string>>();
  o.evaluations = j.at("evaluations").get<std::int64_t>();
  o.diverged = j.at("diverged").get<std::int64_t>();
  o.wall_time_s = j.at("wall_time_s").get<double>();
  o.resumed = j.at("resumed").get<bool>();
  o.details = j.at("details");
  o.gain_names = j.value("gains", std::vector<std::string>{});  // none before sera kept them
  if (o.objective_names.empty()) return o;  // a failed case
  const fs::path front = dir / "front.csv";
  const CsvData csv = ParseCsv(ReadWholeFile(front), front.string());
  o.front = ReadFrontColumns(csv, front, o.objective_names);
  if (!o.gain_names.empty()) o.front_gains = ReadFrontColumns(csv, front, o.gain_names);
  return o;
}

}  // namespace

CaseOutcome ReadCaseOutcome(const fs::path& out, const StudyCase& c) {
  // A stored file that cannot be read back names itself and its case: a
  // study never reports a result it cannot check.
  const fs::path dir = CaseDir(out, c);
  try {
    return ReadStoredOutcome(dir);
  } catch (const std::exception& e) {
    throw std::invalid_argument("case " + c.id + " in '" + dir.string() + "': " + e.what() +
                                "; move the case folder away to rerun it");
  }
}

}  // namespace sera::toolbox
