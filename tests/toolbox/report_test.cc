// `sera report`: escaping of every string from a run folder, the refusal of a
// missing or damaged file (exit 2 naming it), the rule that an existing
// report is never replaced without --overwrite, and the dispatch on what a
// folder holds (tune, compare-less fixtures: analysis, validation). The
// pages in a real browser: tests/browser/report_browser_test.py.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sera/toolbox/io/front_table.h"
#include "sera/toolbox/report/report_html.h"
#include "sera/toolbox/report/run_report.h"
#include "tests/common/cli_run.h"
#include "tests/common/test_files.h"

namespace {

using sera::testing::CliRun;
using sera::testing::ReadText;
using sera::testing::SeraArgv;

const std::string kEvil = "ev'il\" ; $(touch pwned) | <b>x</b> & </script><script>alert(1)</script>";

std::string ReportScratch(const std::string& name) {
  return sera::testing::ProcessDir() + "/report_" + name;
}

void WriteText(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

// One small tune per test process, copied for each test that damages it.
const std::string& SmallTune() {
  static const std::string dir = [] {
    const std::string out = ReportScratch("tune");
    std::filesystem::remove_all(out);
    const std::string config = ReportScratch("tune.yaml");
    WriteText(config, "scenario:\n  duration_s: 3\ntuning:\n  population: 8\n  generations: 2\n  plants:\n"
                      "    - {name: " + nlohmann::json(kEvil + "\nsecond line").dump() + ", payload_kg: 0.0}\n");
    const CliRun run = SeraArgv({"tune", "--config", config, "--quiet", "--threads", "1", "--out", out});
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return out;
  }();
  return dir;
}

std::string CopyOf(const std::string& dir, const std::string& name) {
  const std::string copy = ReportScratch(name);
  std::filesystem::remove_all(copy);
  std::filesystem::copy(dir, copy, std::filesystem::copy_options::recursive);
  std::filesystem::remove(copy + "/report.html");
  return copy;
}

// The JSON data block of a page, as the browser's JSON.parse would read it.
nlohmann::json DataBlock(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"sera-data\">";
  const auto a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const auto b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(ReportHtml, EscapesMarkupQuotesAndAmpersands) {
  EXPECT_EQ(sera::toolbox::HtmlEscape("<a href=\"x\">'&'</a>"), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(sera::toolbox::HtmlEscape("plain ; $(x) | y"), "plain ; $(x) | y");
}

TEST(ReportHtml, ScriptJsonCannotEndItsScriptAndReadsBackUnchanged) {
  const std::string text = kEvil + "\n\u2028\u2029 <!-- -->";
  const nlohmann::json data = {{"name", text}, {"list", {text, 1.5}}};
  const std::string json = sera::toolbox::ScriptJson(data);
  for (const char* bad : {"<", ">", "&", "\u2028", "\u2029"}) EXPECT_EQ(json.find(bad), std::string::npos) << bad;
  EXPECT_EQ(nlohmann::json::parse(json), data);
}

TEST(ReportHtml, Base64MatchesRfc4648) {
  EXPECT_EQ(sera::toolbox::Base64(""), "");
  EXPECT_EQ(sera::toolbox::Base64("f"), "Zg==");
  EXPECT_EQ(sera::toolbox::Base64("fo"), "Zm8=");
  EXPECT_EQ(sera::toolbox::Base64("foobar"), "Zm9vYmFy");
}

TEST(ReportHtml, PageForbidsEveryRequest) {
  const std::string html = sera::toolbox::ReportPageHtml(kEvil, {{"kind", "tune"}, {"meta", {{"title", kEvil}}}});
  EXPECT_NE(html.find("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:;"),
            std::string::npos);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_NE(html.find("<title>ev&#39;il&quot; ; $(touch pwned) | &lt;b&gt;"), std::string::npos);
  // Nothing the browser could fetch (the one http:// is the SVG namespace's name).
  for (const char* fetch : {"src=\"http", "href=\"http", "url(http", "url(//", "@import", "fetch(", "XMLHttpRequest", "https://"})
    EXPECT_EQ(html.find(fetch), std::string::npos) << fetch;
  std::string rest = html;
  for (auto p = rest.find("http://www.w3.org/2000/svg"); p != std::string::npos; p = rest.find("http://www.w3.org/2000/svg"))
    rest.erase(p, 26);
  EXPECT_EQ(rest.find("http://"), std::string::npos);
}

TEST(SeraReport, TunePageHoldsEveryRowAndTheEscapedNames) {
  const std::string dir = CopyOf(SmallTune(), "page");
  const CliRun run = SeraArgv({"report", dir, "--threads", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("re-flew"), std::string::npos) << run.output;
  const std::string html = ReadText(dir + "/report.html");
  // The plant's name (in config.yaml and the responses) never appears raw.
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<b>x</b>"), std::string::npos);
  std::size_t scripts = 0;
  for (auto p = html.find("<script"); p != std::string::npos; p = html.find("<script", p + 1)) ++scripts;
  EXPECT_EQ(scripts, 2u);
  const nlohmann::json data = DataBlock(html);
  EXPECT_EQ(data["kind"], "tune");
  const std::string pareto = ReadText(dir + "/pareto.csv");
  const int lines = static_cast<int>(std::count(pareto.begin(), pareto.end(), '\n'));
  EXPECT_EQ(data["tune"]["rows"].size(), static_cast<size_t>(lines - 1));
  EXPECT_EQ(data["tune"]["responses"]["rows"].size(), data["tune"]["rows"].size());
  EXPECT_NE(data["meta"]["config_yaml"].get<std::string>().find("</script><script>alert(1)</script>"), std::string::npos);
  EXPECT_NE(data["tune"]["responses"]["rows"][0]["plant"].get<std::string>().find(kEvil), std::string::npos);
  EXPECT_NE(data["tune"]["responses"]["cost"].get<std::string>().find("SimulateBatch"), std::string::npos);
}

TEST(SeraReport, NeverReplacesAReportWithoutOverwrite) {
  const std::string dir = CopyOf(SmallTune(), "overwrite");
  WriteText(dir + "/report.html", "an earlier report");
  CliRun run = SeraArgv({"report", dir});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("--overwrite"), std::string::npos) << run.output;
  EXPECT_EQ(ReadText(dir + "/report.html"), "an earlier report");
  const std::string other = ReportScratch("elsewhere.html");
  WriteText(other, "keep me");
  run = SeraArgv({"report", dir, "--out", other});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_EQ(ReadText(other), "keep me");
  run = SeraArgv({"report", dir, "--out", other, "--overwrite", "--quiet"});
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(ReadText(other).rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_FALSE(std::filesystem::exists(other + ".tmp"));
}

TEST(SeraReport, RefusesAChangedParetoCsvNamingIt) {
  const std::string dir = CopyOf(SmallTune(), "changed");
  std::string pareto = ReadText(dir + "/pareto.csv");
  pareto += pareto.substr(pareto.find('\n') + 1, pareto.find('\n', pareto.find('\n') + 1) - pareto.find('\n'));
  WriteText(dir + "/pareto.csv", pareto);
  const CliRun run = SeraArgv({"report", dir});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("pareto.csv"), std::string::npos) << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.html"));
}

TEST(SeraReport, RefusesAWrongCellCountOrANonNumberNamingTheFile) {
  const std::string dir = CopyOf(SmallTune(), "tampered");
  const std::string pareto = ReadText(dir + "/pareto.csv");
  const auto first = pareto.find('\n');
  // One cell too many on the first row.
  WriteText(dir + "/pareto.csv", pareto.substr(0, first + 1) + "1," + pareto.substr(first + 1));
  CliRun run = SeraArgv({"report", dir, "--accept-modified"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("pareto.csv:2"), std::string::npos) << run.output;
  // A gain that is not a number.
  const auto comma = pareto.find(',', first);
  WriteText(dir + "/pareto.csv", pareto.substr(0, first + 1) + "abc" + pareto.substr(comma));
  run = SeraArgv({"report", dir, "--accept-modified"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("pareto.csv': line 2, column 'kp_x': expected a number, got 'abc'"), std::string::npos)
      << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.html"));
}

TEST(SeraReport, RefusesAMissingFileNamingIt) {
  for (const char* file : {"pareto.csv", "config.yaml"}) {
    const std::string dir = CopyOf(SmallTune(), std::string("missing_") + file);
    std::filesystem::remove(dir + "/" + file);
    const CliRun run = SeraArgv({"report", dir});
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_NE(run.output.find(file), std::string::npos) << run.output;
  }
  const std::string empty = ReportScratch("not_a_run");
  std::filesystem::create_directories(empty);
  const CliRun run = SeraArgv({"report", empty});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("is not a folder sera report knows"), std::string::npos) << run.output;
}

TEST(SeraReport, SummaryJsonThatDoesNotParseIsNamed) {
  const std::string dir = CopyOf(SmallTune(), "badjson");
  WriteText(dir + "/summary.json", "{\"command\": \"tune\", ");
  const CliRun run = SeraArgv({"report", dir});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("summary.json"), std::string::npos) << run.output;
}

// Hand-made folders as sera analyze and sera validate will write them.
TEST(SeraReport, AnalysisAndValidationFoldersGetTheirPages) {
  const std::string analysis = ReportScratch("analysis");
  std::filesystem::remove_all(analysis);
  std::filesystem::create_directories(analysis);
  const nlohmann::json a = {{"closed_loop_stable", true}, {"spectral_radius", 0.98}, {"modes", nlohmann::json::array()},
                            {"loops", {{{"name", kEvil}, {"gain_margin_db", 10.0}, {"phase_margin_deg", 45.0},
                                        {"delay_margin_s", 0.05}, {"disk_margin", 0.6}, {"crossover_rad_s", 3.0}}}}};
  WriteText(analysis + "/analysis.json", a.dump());
  CliRun run = SeraArgv({"report", analysis, "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::string html = ReadText(analysis + "/report.html");
  EXPECT_EQ(DataBlock(html)["kind"], "analysis");
  EXPECT_EQ(DataBlock(html)["analysis"], a);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  // A margin that is not a number.
  nlohmann::json bad = a;
  bad["loops"][0]["phase_margin_deg"] = "45";
  WriteText(analysis + "/analysis.json", bad.dump());
  run = SeraArgv({"report", analysis, "--overwrite"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("analysis.json': loops[0].phase_margin_deg is not a number"), std::string::npos) << run.output;

  const std::string validation = ReportScratch("validation");
  std::filesystem::remove_all(validation);
  std::filesystem::create_directories(validation);
  WriteText(validation + "/validation.csv", "row,scenario,tracking,meets_hard_goals,within_rotor_limits\n0,nominal,2.5,true,true\n");
  run = SeraArgv({"report", validation, "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(DataBlock(ReadText(validation + "/report.html"))["kind"], "validation");
  WriteText(validation + "/validation.csv", "row,scenario,tracking,meets_hard_goals,within_rotor_limits\n0,nominal,2.5,yes,true\n");
  run = SeraArgv({"report", validation, "--overwrite"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("validation.csv': line 2, column 'meets_hard_goals': expected true or false, got 'yes'"),
            std::string::npos)
      << run.output;
}

}  // namespace

namespace {

TEST(SeraReport, ComparePageHoldsEveryMethodAndItsPath) {
  const std::string out = ReportScratch("compare");
  std::filesystem::remove_all(out);
  const std::string config = ReportScratch("compare.yaml");
  WriteText(config, "scenario:\n  duration_s: 3\n");
  CliRun run = SeraArgv({"compare", "--config", config, "--methods", "set4,set1,mpc", "--quiet", "--threads", "1", "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = SeraArgv({"report", out, "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json data = DataBlock(ReadText(out + "/report.html"));
  EXPECT_EQ(data["kind"], "compare");
  EXPECT_EQ(data["compare"]["table"]["rows"].size(), 3u);
  ASSERT_EQ(data["compare"]["traj"].size(), 3u);
  EXPECT_EQ(data["compare"]["traj"][0]["links"].size(), 3u);
  // compare.json's verdict as words, one sentence per criterion.
  EXPECT_NE(data["compare"]["verdict"].get<std::string>().find("hard_goals_met: no seeded method ran"), std::string::npos)
      << data["compare"]["verdict"];
  // A damaged compare.csv is named.
  WriteText(out + "/compare.csv", ReadText(out + "/compare.csv") + "mpc,completed,1\n");
  run = SeraArgv({"report", out, "--overwrite"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("compare.csv"), std::string::npos) << run.output;
}

TEST(SeraReport, StudyPageLinksEveryCaseToItsFront) {
  // Study names are folder names; the study file's and the output's paths may hold anything.
  const std::string evil_dir = ReportScratch("study " + kEvil);
  std::filesystem::remove_all(ReportScratch("study ev'il\" ; $(touch pwned) | <b>x<"));
  std::filesystem::create_directories(evil_dir);
  const std::string out = evil_dir + "/out";
  const std::string file = evil_dir + "/study.yaml";
  WriteText(file, "name: tiny"
                      "\noverrides:\n  scenario.duration_s: 3\ngrid:\n  link_length_m: [0.05, 0.1]\nmethods:\n"
                      "  - nsga2: {population: 6, generations: 2}\n  - mpc\nseeds: [1]\n");
  CliRun run = SeraArgv({"study", file, "--quiet", "--threads", "1", "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = SeraArgv({"report", out, "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string html = ReadText(out + "/report.html");
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  const nlohmann::json data = DataBlock(html);
  EXPECT_EQ(data["kind"], "study");
  EXPECT_EQ(data["meta"]["title"], "sera study: tiny");
  EXPECT_EQ(data["meta"]["run_dir"], out);
  EXPECT_EQ(data["study"]["cases"]["rows"].size(), 4u);
  EXPECT_EQ(data["study"]["reference_methods"], nlohmann::json::array({"mpc"}));
  EXPECT_EQ(data["study"]["objectives"], nlohmann::json::array({"tracking", "smoothness"}));
  for (const auto& [id, front] : data["study"]["case_fronts"].items())
    EXPECT_EQ(front["rows"], nlohmann::json(sera::toolbox::ReadFrontTable(out + "/cases/" + id + "/front.csv").rows)) << id;
  EXPECT_GE(data["study"]["case_fronts"].size(), 2u);
  EXPECT_NE(data["study"]["report_md"].get<std::string>().find("Which method to pick"), std::string::npos);
  // A case of the study opens its tune/ page.
  const std::string nsga2_case = data["study"]["cases"]["rows"][0][0];
  run = SeraArgv({"report", out + "/cases/" + nsga2_case, "--quiet", "--threads", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(DataBlock(ReadText(out + "/cases/" + nsga2_case + "/report.html"))["kind"], "tune");
  // A damaged study.csv is named.
  WriteText(out + "/study.csv", ReadText(out + "/study.csv") + "x,y\n");
  run = SeraArgv({"report", out, "--overwrite"});
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("study.csv"), std::string::npos) << run.output;
}

}  // namespace

namespace {

// A tune folder that sera analyze and sera validate wrote into: the page
// carries the margins and each row's validations.
TEST(SeraReport, TunePageCarriesTheFoldersAnalysisAndValidation) {
  const std::string dir = CopyOf(SmallTune(), "with_analysis");
  const nlohmann::json a = {{"closed_loop_stable", false}, {"spectral_radius", 1.02}, {"loops", nlohmann::json::array()}};
  WriteText(dir + "/analysis.json", a.dump());
  WriteText(dir + "/validation.csv", "row,scenario,tracking,meets_hard_goals,within_rotor_limits\n0,gust,3.1,false,true\n");
  const CliRun run = SeraArgv({"report", dir, "--quiet", "--threads", "1"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json data = DataBlock(ReadText(dir + "/report.html"));
  EXPECT_EQ(data["kind"], "tune");
  EXPECT_EQ(data["tune"]["analysis"], a);
  EXPECT_EQ(data["tune"]["validation"]["rows"], nlohmann::json::array({{"0", "gust", "3.1", "false", "true"}}));
}

}  // namespace

namespace {

// The folder sera analyze writes (analysis.json, analysis.png, loops/) gets its page.
TEST(SeraReport, AnalyzeFolderGetsItsPage) {
  const std::string out = ReportScratch("analyze");
  std::filesystem::remove_all(out);
  CliRun run = SeraArgv({"analyze", "--run", SmallTune(), "--row", "knee", "--out", out});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = SeraArgv({"report", out, "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json data = DataBlock(ReadText(out + "/report.html"));
  EXPECT_EQ(data["kind"], "analysis");
  EXPECT_EQ(data["analysis"], nlohmann::json::parse(ReadText(out + "/analysis.json")));
  EXPECT_GT(data["analysis"]["loops"].size(), 0u);
}

}  // namespace
