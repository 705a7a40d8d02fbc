#pragma once
// Files for the tests: a fresh folder of the temporary tree, a whole file as
// text, and whether gnuplot is installed (a test that needs it skips
// without it, never passing silently).
//
//   const std::filesystem::path dir = sera::testing::FreshDir("my_test");
//   if (!sera::testing::GnuplotInstalled()) GTEST_SKIP() << "gnuplot not installed";
//   EXPECT_THAT(sera::testing::ReadText(dir / "report.md"), HasSubstr("..."));

#include <cstdlib>
#include <stdlib.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

namespace sera::testing {

/// TempDir()/name, emptied and created: a run of an earlier suite left there
/// would otherwise be refused by the output rule (or mixed in).
inline std::filesystem::path FreshDir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// A folder of the temporary tree for this test process alone, made once
/// (mkdtemp). A name made of the process id is not enough: ids are reused,
/// and an earlier test process's runs left under it would be refused by the
/// output rule.
inline const std::string& ProcessDir() {
  static const std::string dir = [] {
    std::string pattern = ::testing::TempDir() + "/sera_test_XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) ADD_FAILURE() << "mkdtemp " << pattern << " failed";
    return pattern;
  }();
  return dir;
}

/// The whole file as text ("" when it cannot be read).
inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Whether `gnuplot` runs (looked up once).
inline bool GnuplotInstalled() {
  static const bool installed = std::system("gnuplot --version > /dev/null 2>&1") == 0;
  return installed;
}

/// The seed's idealised case as config text: examples/configs/seed_case.yaml
/// up to its scenario block, then `scenario:` with no approach and
/// scenario_lines (indented two spaces, e.g. "  duration_s: 4\n"), then rest
/// (more top-level blocks, e.g. "tuning:\n  population: 8\n"). For tests
/// whose premise is the seed's airframe (set 1 diverges, Table 5.1's links).
inline std::string SeedCaseYaml(const std::string& scenario_lines = "", const std::string& rest = "") {
  const std::string seed = ReadText(SERA_SOURCE_DIR "/examples/configs/seed_case.yaml");
  const std::size_t scenario = seed.find("\nscenario:");
  if (scenario == std::string::npos) ADD_FAILURE() << "seed_case.yaml has no scenario block";
  return seed.substr(0, scenario + 1) + "scenario:\n  reference: {approach_s: 0}\n" + scenario_lines + rest;
}

}  // namespace sera::testing
