// Runs examples/vol_tables.cc so that it cannot rot: it must print Table 3.1
// beside the seed's numbers, check each of the seed's claims with a verdict,
// and find the two that our model reproduces holding.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace {

using ::testing::HasSubstr;

struct Result {
  int code = -1;
  std::string output;
};

Result RunExample(const std::string& args) {
  const std::filesystem::path exe = std::filesystem::path(SERA_EXAMPLES_DIR) / "example_vol_tables";
  Result r;
  if (!std::filesystem::exists(exe)) {
    r.output = "missing " + exe.string() + " (build the example_vol_tables target)";
    return r;
  }
  FILE* pipe = popen((exe.string() + " " + args + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) r.output += buffer;
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(VolTablesExample, PrintsTable31BesideTheSeedsAndChecksItsClaims) {
  const Result r = RunExample("");
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("Table 3.1"));
  // The seed's numbers come from examples/seed_tables/table_3_1_vol.csv.
  EXPECT_THAT(r.output, HasSubstr("(253±59)"));
  EXPECT_THAT(r.output, HasSubstr("(84%±11%)"));
  EXPECT_THAT(r.output, HasSubstr("Pessimistic with NN (K=4)"));
  EXPECT_THAT(r.output, HasSubstr("Realistic with Bayes"));
  EXPECT_THAT(r.output, HasSubstr("learning was needed at step t exactly when"));
  // Every claim gets a verdict; these two hold on our runs.
  EXPECT_THAT(r.output, HasSubstr("[holds] always learning has the most failures"));
  EXPECT_THAT(r.output, HasSubstr("[holds] the pessimistic strategy learns least"));
  for (const char* claim : {"always learning has the lowest decision accuracy",
                            "NN-based VOL has fewer failures and fewer decisions to learn",
                            "every VOL variant with the NN model has fewer failures than no learning"}) {
    EXPECT_THAT(r.output, HasSubstr(claim));
  }
  EXPECT_THAT(r.output, HasSubstr("Where ours differs from the seed"));
  EXPECT_EQ(RunExample("--bogus").code, 2);
}

}  // namespace
