// Runs examples/reflect_tables.cc with a tiny episode budget so that it
// cannot rot: it must print Figure 2.3 and Tables 2.3-2.4 beside the seed's
// numbers and give a computed verdict for each claim; the claims that follow
// from the strategy's rules (a stricter dCQ_e never lowers alpha; situations
// that are not new cost nothing) must hold.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include "tests/common/cli_run.h"

namespace {

using ::testing::HasSubstr;

TEST(ReflectTablesExample, PrintsTheSeedsTablesAndChecksItsClaims) {
  const std::filesystem::path exe = std::filesystem::path(SERA_EXAMPLES_DIR) / "example_reflect_tables";
  ASSERT_TRUE(std::filesystem::exists(exe)) << exe;
  const sera::testing::CliRun run = sera::testing::RunShell(exe.string() + " 0.001 1 2");
  const std::string& out = run.output;
  ASSERT_EQ(run.exit_code, 0) << out;
  EXPECT_THAT(out, HasSubstr("Figure 2.3"));
  EXPECT_THAT(out, HasSubstr("Table 2.3"));
  EXPECT_THAT(out, HasSubstr("Table 2.4"));
  EXPECT_THAT(out, HasSubstr("18400/105783"));  // the seed's totals, read from its CSV
  // The rules' own consequences are reported as such, never as findings.
  EXPECT_THAT(out, HasSubstr("[by construction] 2."));
  EXPECT_THAT(out, HasSubstr("[by construction] 7."));
  EXPECT_THAT(out, HasSubstr("[by construction] 17."));
  EXPECT_THAT(out, ::testing::Not(HasSubstr("[holds] 2.")));
  // Every claim of notes §5 and R1-R3 gets one of the four verdicts, with its numbers.
  for (const char* id : {"1a", "1b", "3a", "4", "5", "6", "8b", "9", "12", "13", "16", "18", "20", "21", "22", "23",
                         "24", "R2", "R3"}) {
    EXPECT_THAT(out, ::testing::ContainsRegex(std::string("\\[(holds|does not hold|not checked|by construction)\\] ") +
                                                 id + "\\."))
        << id;
  }
  EXPECT_THAT(out, HasSubstr("verdicts:"));
}

}  // namespace
