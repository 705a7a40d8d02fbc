// sera-study-mpi against the serial `sera study` on a tiny study: the same
// tables (study.csv apart from wall times), NSGA-II and sweep cases alike, and a SIGKILLed MPI job resumed
// without redoing finished cases. Skipped when OpenMPI is not installed.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/common/cli_run.h"
#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

namespace fs = std::filesystem;

fs::path MpiBinary() { return fs::path(SERA_BINARY).parent_path() / "sera-study-mpi"; }

std::string Mpirun() {
  // OpenMPI refuses more ranks than cores without --oversubscribe and root
  // without --allow-run-as-root.
  // Under AddressSanitizer the ranks keep every check but the leak check:
  // OpenMPI's runtime (its dlopen()ed components) leaks at exit.
#if defined(__SANITIZE_ADDRESS__)
  const char* sanitizer = " -x ASAN_OPTIONS=detect_leaks=0";
#else
  const char* sanitizer = "";
#endif
  return std::string("mpirun --oversubscribe") + (geteuid() == 0 ? " --allow-run-as-root" : "") + sanitizer + " -np 2 ";
}

bool MpiAvailable(std::string* why) {
  if (!fs::exists(MpiBinary())) {
    *why = "sera-study-mpi was not built (no OpenMPI at configure time)";
    return false;
  }
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) {
    *why = "mpirun is not on PATH";
    return false;
  }
  return true;
}

// study.csv without its wall_time_s column.
std::string WithoutWallTimes(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, out;
  int wall = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (wall < 0)
      for (size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == "wall_time_s") wall = static_cast<int>(i);
    if (wall >= 0 && wall < static_cast<int>(cells.size())) cells.erase(cells.begin() + wall);
    for (const auto& c : cells) out += c + ",";
    out += "\n";
  }
  return out;
}

const char* kTiny = R"(name: tiny_mpi
overrides: {scenario.duration_s: 2}
grid: {link_length_m: [0.1, 0.15]}
methods:
  - {nlopt: {epsilons: 1, budget: 16}}
  - {nsga2: {population: 8, generations: 2, initial_population: set4}}
seeds: [1, 2, 3]
)";

fs::path MakeStudyDir(const std::string& name) {
  // Of this process: two suites at once (a checkout beside CI) never share
  // it, nor the pkill pattern of the killed-job test.
  const fs::path dir = fs::temp_directory_path() / ("sera_study_mpi_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.yaml") << kTiny;
  return dir;
}

TEST(StudyMpi, TwoRanksGiveTheSerialTables) {
  std::string why;
  if (!MpiAvailable(&why)) GTEST_SKIP() << why;
  const fs::path dir = MakeStudyDir("equal");
  const auto serial = testing::Sera("study " + (dir / "tiny.yaml").string() + " --out " + (dir / "serial").string() +
                                    " --threads 1 --quiet");
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  const std::string command = Mpirun() + MpiBinary().string() + " " + (dir / "tiny.yaml").string() + " --out " +
                              (dir / "mpi").string() + " --threads 1 --progress > " + (dir / "mpi.log").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadWholeFile(dir / "mpi.log");
  const std::string log = ReadWholeFile(dir / "mpi.log");
  EXPECT_THAT(log, ::testing::HasSubstr("this session ran 12 (0 failed)")) << log;
  // Both ranks took cases (dynamic scheduling hands them out as they free up).
  EXPECT_THAT(log, ::testing::HasSubstr("[rank 0] case")) << log;
  EXPECT_THAT(log, ::testing::HasSubstr("[rank 1] case")) << log;
  EXPECT_EQ(WithoutWallTimes(dir / "serial" / "study.csv"), WithoutWallTimes(dir / "mpi" / "study.csv"));
  for (const char* f : {"summary.csv", "tests.csv", "attainment/link_length_m=0.15__nlopt.csv",
                        "attainment/link_length_m=0.15__nsga2.csv"})
    EXPECT_EQ(ReadWholeFile(dir / "serial" / f), ReadWholeFile(dir / "mpi" / f)) << f;
}

TEST(StudyMpi, KilledJobResumesWithoutRedoingFinishedCases) {
  std::string why;
  if (!MpiAvailable(&why)) GTEST_SKIP() << why;
  const fs::path dir = MakeStudyDir("killed");
  const fs::path out = dir / "mpi";
  const fs::path first_done = out / "cases" / "link_length_m=0.1__nlopt__seed=1" / "done";
  // The job in its own process group, SIGKILLed as a whole once a case is done.
  const std::string job = Mpirun() + MpiBinary().string() + " " + (dir / "tiny.yaml").string() + " --out " +
                          out.string() + " --threads 1 --quiet > /dev/null 2>&1";
  std::ofstream(dir / "kill.sh") << "setsid sh -c '" << job << "' &\npid=$!\nfor i in $(seq 2400); do [ -e '"
                                  << first_done.string() << "' ] && break; sleep 0.05; done\n"
                                  << "kill -KILL -- -$pid\nwait $pid\n"
                                  // mpirun's ranks may sit in process groups of their own: kill
                                  // the rest of the job too, and wait until no rank is left.
                                  << "pkill -KILL -f '" << (dir / "tiny.yaml").string() << "'\n"
                                  << "for i in $(seq 200); do pgrep -f '" << (dir / "tiny.yaml").string()
                                  << "' > /dev/null || break; sleep 0.05; done\nexit 0\n";
  ASSERT_EQ(std::system(("bash " + (dir / "kill.sh").string()).c_str()), 0);
  ASSERT_TRUE(fs::exists(first_done)) << "the job finished no case within 120 s before it was killed";
  const auto stamp = fs::last_write_time(first_done);
  const std::string resume = Mpirun() + MpiBinary().string() + " " + (dir / "tiny.yaml").string() + " --out " +
                             out.string() + " --threads 1 --quiet --resume > " + (dir / "resume.log").string() + " 2>&1";
  ASSERT_EQ(std::system(resume.c_str()), 0) << ReadWholeFile(dir / "resume.log");
  const std::string log = ReadWholeFile(dir / "resume.log");
  EXPECT_THAT(log, ::testing::HasSubstr("12 ok, 0 failed, 0 not run")) << log;
  EXPECT_THAT(log, ::testing::Not(::testing::HasSubstr("skipped 0 finished"))) << log;
  EXPECT_EQ(fs::last_write_time(first_done), stamp);  // not run again
  const auto serial = testing::Sera("study " + (dir / "tiny.yaml").string() + " --out " + (dir / "serial").string() +
                                    " --threads 1 --quiet");
  ASSERT_EQ(serial.exit_code, 0) << serial.output;
  EXPECT_EQ(WithoutWallTimes(dir / "serial" / "study.csv"), WithoutWallTimes(out / "study.csv"));
}

}  // namespace
}  // namespace sera::toolbox
