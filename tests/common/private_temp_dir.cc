// Every test process writes its temporary files under a folder of its own,
// removed when its tests end: TEST_TMPDIR (GoogleTest's TempDir()) and
// TMPDIR (std::filesystem::temp_directory_path, and the sera runs, gnuplot
// and scripts the tests spawn) point there. Without it a suite run left
// about 180 MB of fixtures and runs in /tmp. A process that crashes leaves
// its folder (sera_tests_XXXXXX under the TMPDIR it started with) behind.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

namespace {

class PrivateTempDir : public ::testing::Environment {
 public:
  void SetUp() override {
    const char* base = std::getenv("TMPDIR");
    std::string name = std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/sera_tests_XXXXXX";
    std::vector<char> buffer(name.begin(), name.end());
    buffer.push_back('\0');
    if (::mkdtemp(buffer.data()) == nullptr) return;  // the tests then use the shared folder, as before
    dir_ = buffer.data();
    ::setenv("TEST_TMPDIR", dir_.c_str(), 1);
    ::setenv("TMPDIR", dir_.c_str(), 1);
  }
  void TearDown() override {
    if (dir_.empty()) return;
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }

 private:
  std::string dir_;
};

// GoogleTest owns and deletes the environment.
[[maybe_unused]] ::testing::Environment* const kPrivateTempDir =
    ::testing::AddGlobalTestEnvironment(new PrivateTempDir);

}  // namespace
