// The fuzz smoke of `make test`: every committed input of tests/fuzz/corpus/
// (seeds and the regression inputs the fuzzers found) is replayed through
// its libFuzzer harness, compiled here by the ordinary compiler with no
// libFuzzer: each input must give a result or std::invalid_argument, never a
// crash, another exception or a hang. `make fuzz` runs the harnesses proper
// (clang, ASan + UBSan, 10^6 inputs each).
#include <signal.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

// Each harness under its own name, so that the four link into one test.
#define LLVMFuzzerTestOneInput FuzzYamlConfig
#include "tests/fuzz/yaml_config_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput FuzzGainsCsv
#include "tests/fuzz/gains_csv_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput FuzzMaze
#include "tests/fuzz/maze_fuzzer.cc"
#undef LLVMFuzzerTestOneInput
#define LLVMFuzzerTestOneInput FuzzCheckpoint
#include "tests/fuzz/checkpoint_fuzzer.cc"
#undef LLVMFuzzerTestOneInput

namespace {

namespace fs = std::filesystem;

using Harness = int (*)(const std::uint8_t*, std::size_t);

struct Target {
  const char* corpus;
  Harness harness;
  std::size_t at_least;  // inputs committed for it
};

class FuzzCorpusReplay : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzCorpusReplay, EveryCommittedInputIsHandled) {
  const Target& t = GetParam();
  const fs::path dir = fs::path(SERA_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / t.corpus;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> inputs;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file()) inputs.push_back(entry.path());
  }
  ASSERT_GE(inputs.size(), t.at_least) << dir;
  // A hang ends the process by SIGALRM (a failed test, not a stuck suite):
  // the whole corpus takes well under a second.
  alarm(60);
  for (const fs::path& input : inputs) {
    std::ifstream in(input, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    SCOPED_TRACE(input.string());
    EXPECT_EQ(t.harness(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
  alarm(0);
  // The gains harness reads through a file of its own.
  for (const char* dir : {"/dev/shm", "/tmp"}) {
    std::remove((std::string(dir) + "/sera_gains_fuzz_" + std::to_string(getpid()) + ".csv").c_str());
  }
}

INSTANTIATE_TEST_SUITE_P(Harnesses, FuzzCorpusReplay,
                         ::testing::Values(Target{"yaml_config", FuzzYamlConfig, 4}, Target{"gains_csv", FuzzGainsCsv, 2},
                                           Target{"maze", FuzzMaze, 2}, Target{"checkpoint", FuzzCheckpoint, 1}),
                         [](const ::testing::TestParamInfo<Target>& info) { return std::string(info.param.corpus); });

}  // namespace
