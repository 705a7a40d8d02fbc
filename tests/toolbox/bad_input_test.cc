// The catalogue of bad input (issue 13): each case runs `sera` as a user
// would and checks the exit code and a fragment of the message. Exit 2 for
// every bad input, with a message naming the field or option; a few valid
// inputs that used to be refused are here too, with exit 0.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/common/cli_run.h"

namespace {

namespace fs = std::filesystem;

struct Case {
  const char* name;
  std::string args;  // after `sera`, through the shell; @ is replaced by the fixture folder
  int exit_code;
  const char* fragment;
};

// The fixture folder with every bad file the cases name.
const fs::path& Fixtures() {
  static const fs::path dir = [] {
    // One folder per process: ctest -j runs the cases as parallel processes.
    const fs::path d = fs::path(::testing::TempDir()) / ("bad_input_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    auto write = [&](const char* name, const std::string& text) {
      std::ofstream(d / name, std::ios::binary) << text;
    };
    write("short.yaml", "scenario:\n  duration_s: 2\n");
    write("alloc.yaml", "controller:\n  allocation: mix\n");
    write("band.yaml", "plant:\n  rotor_force_limits: {min_n: 8, max_n: 2}\n");
    write("approach.yaml", "scenario:\n  reference: {approach_s: 99}\n");
    write("altitude.yaml", "tuning:\n  goals: [{type: tracking}, {type: min_altitude, min_m: .nan}]\n");
    write("payload.yaml", "plant:\n  payload_kg: 0.1\n");
    write("dup.yaml", "scenario:\n  duration_s: 4\n  duration_s: 8\n");
    write("twodoc.yaml", "scenario:\n  duration_s: 4\n---\nscenario:\n  duration_s: 8\n");
    write("strtag.yaml", "scenario:\n  sample_time_s: !!str 0.1\n");
    write("quoted.yaml", "scenario:\n  duration_s: '4'\n");
    std::string deep = "a:\n";
    for (int k = 1; k <= 40; ++k) deep += std::string(2 * k, ' ') + "a:\n";
    write("deep.yaml", deep + std::string(82, ' ') + "1\n");
    write("flowdeep.yaml", "plant: " + std::string(5000, '[') + std::string(5000, ']') + "\n");
    write("nonmultiple.yaml", "scenario:\n  duration_s: 1.01\n");
    write("tiny_dt.yaml", "scenario:\n  sample_time_s: 1.0e-300\n");
    write("micro_dt.yaml", "scenario:\n  sample_time_s: 1.0e-6\n");
    write("unknown.yaml", "scenario:\n  duraton_s: 4\n");
    write("broken.yaml", "scenario: [1, 2\n");
    write("hexint.yaml", "tuning:\n  population: 0x10\n");
    write("strbool.yaml", "strict: 'true'\n");
    write("emptydoc.yaml", "");
    write("comma.yaml", "# a comment\n  ,scenario: {duration_s: 4}\n");
    write("comma2.yaml", "scenario:\n  duration_s: 4\n---\n,\n");
    write("huge.yaml", "scenario:\n  duration_s: 4\n" + std::string(1 << 20, '#') + "\n");
    const std::string gains_header =
        "kp_x,ki_x,kd_x,kp_y,ki_y,kd_y,kp_z,ki_z,kd_z,kp_phi,ki_phi,kd_phi,kp_theta,ki_theta,kd_theta,kp_psi,ki_psi,"
        "kd_psi,kp_eta1,ki_eta1,kd_eta1,kp_eta2,ki_eta2,kd_eta2,kp_eta3,ki_eta3,kd_eta3";
    std::string row;
    for (int k = 0; k < 27; ++k) row += std::string(k ? "," : "") + "1";
    write("wide.csv", gains_header + "\n" + row + ",5\n");
    write("narrow.csv", gains_header + "\n" + row.substr(0, row.size() - 2) + "\n");
    write("dupcol.csv", gains_header + ",kp_x\n" + row + ",1\n");
    write("hex.csv", gains_header + "\n0x10" + row.substr(1) + "\n");
    write("inf.csv", gains_header + "\ninf" + row.substr(1) + "\n");
    write("nul.csv", gains_header + "\n1" + std::string(1, '\0') + row.substr(1) + "\n");
    write("unclosed.csv", gains_header + "\n\"1" + row.substr(1) + "\n");
    write("quote_inside.csv", gains_header + "\n1\"2" + row.substr(1) + "\n");
    write("fourlinks.csv", gains_header + ",kp_eta4,ki_eta4,kd_eta4\n" + row + ",1,1,1\n");
    std::string one_link_header = gains_header.substr(0, gains_header.find(",kp_eta2"));
    write("onelink.csv", one_link_header + "\n" + row.substr(0, 2 * 21 - 1) + "\n");
    write("nogainscol.csv", "a,b\n1,2\n");
    write("headeronly.csv", gains_header + "\n");
    // Valid: BOM, CRLF, quoted header cells and a quoted cell with a comma in an extra column.
    write("rfc.csv", "\xEF\xBB\xBF\"kp_x\"" + gains_header.substr(4) + ",note\r\n" + row + ",\"a, \"\"b\"\"\"\r\n");
    write("twomazes_S.txt", "S.S\n..G\n");
    write("badchar.txt", "S.x\n..G\n");
    write("emptymaze.txt", "");
    write("nogoal.txt", "S..\n...\n");
    write("ragged.txt", "S..\n.G\n");
    write("a_file", "not a folder\n");
    write("garbage.ckpt", "hello, not a checkpoint\n");
    write("old.ckpt", std::string("SERA-NSGA2-STATE") + std::string(40, '\0'));
    write("truncated.ckpt", "sera-checkpoint 1\nfingerprint 100\n{\"a\":1}\n");
    write("badjson.ckpt", "sera-checkpoint 1\nfingerprint 5\n{abc}\nSERA");
    write("existing.ckpt", "sera-checkpoint 1\nfingerprint 2\n{}\n");
    fs::create_directories(d / "a_folder");
    // --- round 2 (issue 24): silent acceptances and unclear errors
    write("spaced_header.csv", [&] {
      std::string spaced;
      for (char c : gains_header) spaced += c == ',' ? std::string(", ") : std::string(1, c);
      return spaced + "\n" + row + "\n";
    }());
    write("goal_twice.yaml", "tuning:\n  goals:\n    - {type: tracking}\n    - {type: tracking}\n");
    write("tilt_goal_80.yaml", "tuning:\n  goals:\n    - {type: tracking}\n    - {type: max_tilt, max_deg: 85, hard: true}\n");
    write("goals_list.yaml", "tuning:\n  goals:\n    - {type: tracking}\n    - {type: smoothness}\n");
    write("plants_twice.yaml", "tuning:\n  plants:\n    - {name: a, payload_kg: 0}\n    - {name: a, payload_kg: 0.1}\n");
    write("plants_list.yaml", "tuning:\n  plants:\n    - {payload_kg: 0}\n");
    std::string many_plants = "tuning:\n  plants:\n";
    for (int k = 0; k < 65; ++k) many_plants += "    - {payload_kg: " + std::to_string(k * 0.001) + "}\n";
    write("plants_65.yaml", many_plants);
    write("gravity0.yaml", "plant:\n  gravity_mps2: 0\nscenario:\n  duration_s: 2\n");
    write("study_dot.yaml", "name: '.'\nmethods: [mpc]\n");
    write("study_dotdot.yaml", "name: '..'\nmethods: [mpc]\n");
    write("study_same_value.yaml", "name: s\ngrid:\n  link_length_m: [0.1, 0.10]\nmethods: [mpc]\n");
    write("study_override_and_grid.yaml",
          "name: s\noverrides:\n  scenario.duration_s: 4\ngrid:\n  scenario.duration_s: [2, 4]\nmethods: [mpc]\n");
    std::string grid = "name: s\ngrid:\n";
    for (const char* key : {"a", "b", "c"}) {
      grid += std::string("  scenario.") + key + ": [";
      for (int k = 0; k < 100; ++k) grid += (k ? ", " : "") + std::to_string(k);
      grid += "]\n";
    }
    write("study_million.yaml", grid + "methods: [mpc]\n");
    fs::create_directories(d / "bad_summary");
    write("bad_summary/config.yaml", "scenario:\n  duration_s: 2\n");
    write("bad_summary/pareto.csv", gains_header + "\n" + row + "\n");
    write("bad_summary/summary.json", "{\"objectives\": [\"tracking\",");
    return d;
  }();
  return dir;
}

std::string Expand(const std::string& args) {
  std::string out;
  for (char c : args) out += c == '@' ? Fixtures().string() : std::string(1, c);
  return out;
}

const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
      // --- command line
      {"MisspeltSubcommand", "tnue", 2, "unknown subcommand 'tnue'"},
      {"MisspeltLearnSubcommand", "learn rset", 2, "unknown subcommand 'rset'"},
      {"NoSubcommand", "", 2, "subcommand"},
      {"UnknownOption", "optimize --problem zdt1 --populaton 8", 2, "--populaton"},
      {"SeedMinusOne", "optimize --problem zdt1 --seed -1", 2, "expected a seed"},
      {"SeedNotANumber", "learn reset --seed abc", 2, "expected a seed"},
      {"TuneSeedNegative", "tune --seed -5", 2, "expected a seed"},
      {"VolSeedTooLarge", "learn vol --seed 18446744073709551616", 2, "expected a seed"},
      {"AlphaZeroReadableBound", "learn reset --alpha 0", 2, "expected a number in (0, 1], got '0'"},
      {"EpsilonAboveOne", "learn reset --epsilon 2", 2, "expected a number in [0, 1]"},
      {"LinkLengthZeroReadable", "simulate --link-length 0", 2, "expected a finite number > 0, got '0'"},
      {"PayloadNegative", "simulate --payload -1", 2, "expected a finite number >= 0"},
      {"CompareLinkMassNegative", "compare --link-mass -1", 2, "expected a finite number > 0"},
      {"TuneLinkLengthNaN", "tune --link-length nan", 2, "expected a finite number > 0"},
      {"RunsZero", "learn reset --runs 0", 2, "expected an integer in [1, 100000]"},
      {"MaxStepsZero", "learn reset --max-steps 0", 2, "expected an integer in [1, 10000000]"},
      {"VolPeAboveOne", "learn vol --pe 2", 2, "--pe"},
      {"ResetTuneRangeReversed", "learn reset-tune --recovery-limits 5 2", 2, "LO <= HI"},
      {"BoundaryWithBlocks", "learn reset --env blocks --boundary stay", 2, "--boundary: only for mazes"},
      {"BoundaryWithBlocksInTune", "learn reset-tune --env blocks --boundary fail", 2, "--boundary: only for mazes"},
      {"EpsilonRangeWithFixedEpsilon", "learn reset-tune --fixed-epsilon --epsilon-range 0.1 0.2", 2,
       "--epsilon-range: not with --fixed-epsilon"},
      {"EpsilonWithoutFixedEpsilon", "learn reset-tune --epsilon 0.2", 2, "add --fixed-epsilon"},
      {"FrontWithoutNsga2", "compare --front @/a_folder --methods set4", 2, "--front: only the nsga2 method"},
      {"CompareBudgetTooSmall", "compare --budget 5", 2, "--budget"},
      {"CompareUnknownMethod", "compare --methods set4,foo", 2, "foo"},
      {"OptimizeUnknownProblem", "optimize --problem zdt9", 2, "expected one of"},
      {"OptimizePopulationTooSmall", "optimize --problem zdt1 --population 2", 2, "--population"},
      {"TunePopulationTooSmall", "tune --population 2", 2, "--population"},
      {"TuneObjectivesUnknown", "tune --objectives g3", 2, "--objectives"},
      {"TuneThreadsNegative", "tune --threads -1 --population 8 --generations 0", 2, "--threads"},
      // A value of the wrong type names its option and what it takes, not CLI11's "Could not convert".
      {"TuneGenerationsNotAnInteger", "tune --generations abc", 2, "--generations: expected an integer, got 'abc'"},
      {"SimulatePlantNotAnInteger", "simulate --plant 1.5", 2, "--plant: expected"},
      // Every command's --threads is bounded where it is parsed, as tune's.
      {"CompareThreadsHuge", "compare --threads 1e9", 2, "--threads: expected an integer in [0, 4096], got '1e9'"},
      {"ReflectThreadsHuge", "learn reflect --threads 99999", 2, "--threads: expected an integer in [0, 4096]"},
      {"OptimizeThreadsHuge", "optimize --problem zdt1 --threads 99999", 2,
       "--threads: expected an integer in [0, 4096]"},
      {"StudyThreadsNotAnInteger", "study @/study_million.yaml --threads x", 2,
       "--threads: expected an integer in [0, 4096], got 'x'"},
      {"LearnVolThreadsHuge", "learn vol --threads 5000", 2, "--threads: expected an integer in [0, 4096], got '5000'"},
      {"SimulateUnknownIntegrator", "simulate --integrator euler", 2, "euler"},
      // --- YAML configuration
      {"YamlDuplicateKey", "simulate --config @/dup.yaml", 2, "key 'duration_s' given twice"},
      {"UnknownAllocation", "simulate --config @/alloc.yaml", 2, "controller.allocation: unknown allocation 'mix'"},
      {"RotorBandInverted", "simulate --config @/band.yaml", 2, "plant.rotor_force_limits.max_n"},
      {"ApproachLongerThanFlight", "simulate --config @/approach.yaml", 2, "scenario.reference.approach_s"},
      {"MinAltitudeNaN", "tune --config @/altitude.yaml --generations 0", 2, "tuning.goals[1].min_m"},
      {"PayloadsOverKnownPayload", "tune --config @/payload.yaml --payloads 0,0.1 --generations 0", 2,
       "--payloads: the config's plant.payload_kg (0.1 kg) is in the controller's model"},
      {"YamlSecondDocument", "simulate --config @/twodoc.yaml", 2,
       "holds more than one YAML document, expected one (a second '---' starts at line 3, column 1)"},
      {"YamlLoneCommaAfterComment", "simulate --config @/comma.yaml", 2,
       "not valid YAML: no value can start with ',' (line 2, column 3)"},
      {"YamlCommaSecondDocument", "simulate --config @/comma2.yaml", 2, "holds more than one YAML document"},
      {"YamlLargerThanOneMiB", "simulate --config @/huge.yaml", 2, "larger than the 1048576 bytes (1 MiB)"},
      {"YamlEndlessFile", "simulate --config /dev/zero", 2, "is not a regular file"},
      {"YamlStrTagIsNotANumber", "simulate --config @/strtag.yaml", 2, "expected a number, got the string '0.1'"},
      {"YamlQuotedNumber", "simulate --config @/quoted.yaml", 2, "expected a number, got the string '4'"},
      {"YamlTooDeep", "simulate --config @/deep.yaml", 2, "nested deeper than 32 levels"},
      {"YamlFlowTooDeep", "simulate --config @/flowdeep.yaml", 2, "nested"},
      {"YamlUnknownKey", "simulate --config @/unknown.yaml", 2, "unknown key 'scenario.duraton_s'"},
      {"YamlBroken", "simulate --config @/broken.yaml", 2, "not valid YAML"},
      {"YamlHexInteger", "tune --config @/hexint.yaml", 2, "expected a decimal integer, got '0x10'"},
      {"YamlQuotedBoolean", "simulate --config @/strbool.yaml", 2, "expected true or false"},
      {"YamlMissingFile", "simulate --config @/nothere.yaml", 2, "nothere.yaml"},
      {"DurationNotMultipleOfSampleTime", "simulate --config @/nonmultiple.yaml", 2,
       "not a whole number of samples of 0.02 s (50.5); use 1 or 1.02"},
      {"SampleTimeUnderflowsSampleCount", "simulate --config @/tiny_dt.yaml", 2, "samples, expected at most 2000000"},
      {"SampleTimeMicroseconds", "simulate --config @/micro_dt.yaml", 2, "samples, expected at most 2000000"},
      {"TuneDurationNotMultiple", "tune --config @/nonmultiple.yaml", 2, "not a whole number of samples"},
      // --- gains CSV
      {"GainsRowWiderThanHeader", "simulate --gains @/wide.csv", 2, "row has 28 cells, the header has 27"},
      {"GainsRowNarrowerThanHeader", "simulate --gains @/narrow.csv", 2, "row has 26 cells, the header has 27"},
      {"GainsDuplicateColumn", "simulate --gains @/dupcol.csv", 2, "column 'kp_x' appears twice"},
      {"GainsHexNumber", "simulate --gains @/hex.csv", 2, "column 'kp_x' is not a finite decimal number ('0x10')"},
      {"GainsInfinity", "simulate --gains @/inf.csv", 2, "not a finite decimal number ('inf')"},
      {"GainsEmbeddedNul", "simulate --gains @/nul.csv", 2, "NUL byte"},
      {"GainsUnclosedQuote", "simulate --gains @/unclosed.csv", 2, "quoted cell never closed"},
      {"GainsQuoteInsideCell", "simulate --gains @/quote_inside.csv", 2, "a quote inside an unquoted cell"},
      {"GainsFourLinksOnThreeLinkArm", "simulate --gains @/fourlinks.csv", 2,
       "holds joint gains for 4 link(s), the arm has 3"},
      {"GainsOneLinkOnThreeLinkArm", "simulate --gains @/onelink.csv", 2,
       "holds joint gains for 1 link(s), the arm has 3"},
      {"GainsNoGainColumns", "simulate --gains @/nogainscol.csv", 2, "holds joint gains for 0 link(s)"},
      {"GainsEndlessFile", "simulate --gains /dev/zero", 2, "--gains: '/dev/zero' is not a regular file"},
      {"GainsCommaSpaceHeaderIsAccepted", "simulate --config @/short.yaml --gains @/spaced_header.csv", 0, "gains"},
      {"GainsHeaderOnly", "simulate --gains @/headeronly.csv", 2, "has 0 gain rows"},
      {"GainsRowOutOfRange", "simulate --config @/short.yaml --gains @/rfc.csv --row 3", 2, "row 3 does not exist"},
      {"GainsMissingFile", "simulate --gains @/missing.csv", 2, "file '"},
      {"GainsUnknownSet", "simulate --gains set9", 2, "neither a gain set"},
      {"RowWithNamedSet", "simulate --gains set4 --row 2", 2, "--row: only with a gains CSV file"},
      {"RowWithoutGains", "simulate --row 2", 2, "--row: only with --gains"},
      {"GainsRfcBomCrlfQuotedIsAccepted", "simulate --config @/short.yaml --gains @/rfc.csv", 0, "gains"},
      // --- mazes
      {"MazeTwoStarts", "learn reset --env @/twomazes_S.txt --runs 1", 2, "second start 'S'"},
      {"MazeBadCharacter", "learn reset --env @/badchar.txt --runs 1", 2, "unexpected character"},
      {"MazeEmpty", "learn reset --env @/emptymaze.txt --runs 1", 2, "maze"},
      {"MazeNoGoal", "learn reset --env @/nogoal.txt --runs 1", 2, "no goal 'G'"},
      {"MazeMissing", "learn reset --env @/nomaze.txt --runs 1", 2, "nomaze"},
      // --- output paths and checkpoints
      {"OptimizeOutIsAFile", "optimize --problem zdt1 --out @/a_file", 2, "--out: '"},
      {"TuneOutIsAFile", "tune --population 8 --generations 0 --out @/a_file", 2, "exists and is not a folder"},
      {"CompareOutIsAFile", "compare --methods set4 --out @/a_file", 2, "exists and is not a folder"},
      {"SimulateOutIsAFile", "simulate --config @/short.yaml --out @/a_file", 2, "exists and is not a folder"},
      {"LearnVolOutIsAFile", "learn vol --runs 1 --out @/a_file", 2, "exists and is not a folder"},
      {"ResetSweepOutIsAFile", "learn reset-sweep --runs 1 --out @/a_file", 2, "exists and is not a folder"},
      {"ResetOutUnderAFile", "learn reset --runs 1 --out @/a_file/sub", 2, "--out: cannot create folder"},
      {"ResumeWithoutCheckpoint", "optimize --problem zdt1 --resume", 2, "--resume: needs --checkpoint"},
      {"ResumeAndOverwrite", "optimize --problem zdt1 --checkpoint @/existing.ckpt --resume --overwrite", 2,
       "cannot be combined with --resume"},
      {"CheckpointExists", "optimize --problem zdt1 --checkpoint @/existing.ckpt", 2, "already exists"},
      {"CheckpointFolderMissing", "optimize --problem zdt1 --checkpoint @/nowhere/x.ckpt", 2, "does not exist"},
      {"CheckpointIsAFolder", "optimize --problem zdt1 --checkpoint @/a_folder", 2, "is a folder"},
      {"ResumeMissingCheckpoint", "optimize --problem zdt1 --checkpoint @/none.ckpt --resume", 2, "does not exist"},
      {"ResumeGarbageCheckpoint", "optimize --problem zdt1 --checkpoint @/garbage.ckpt --resume", 2,
       "not a sera checkpoint"},
      {"ResumeOldFormatCheckpoint", "optimize --problem zdt1 --checkpoint @/old.ckpt --resume", 2, "older sera"},
      {"ResumeTruncatedCheckpoint", "optimize --problem zdt1 --checkpoint @/truncated.ckpt --resume", 2,
       "damaged checkpoint"},
      {"ResumeBadFingerprintJson", "optimize --problem zdt1 --checkpoint @/badjson.ckpt --resume", 2,
       "damaged checkpoint"},
      {"TuneResumeDamagedCheckpoint", "tune --checkpoint @/truncated.ckpt --resume --population 8", 2,
       "damaged checkpoint"},
      {"TuneOutEmpty", "tune --out ''", 2, "--out: expected a value, got an empty string"},
      {"SimulateOutEmpty", "simulate --out ''", 2, "--out: expected a value"},
      {"LearnVolOutEmpty", "learn vol --out ''", 2, "--out: expected a value"},
      {"SelectOutEmpty", "select --run @/a_folder --out ''", 2, "--out: expected a value"},
      // --- goals, plants, warm starts (round 2)
      {"GoalListedTwice", "tune --config @/goal_twice.yaml", 2, "goal 'tracking' is listed twice"},
      {"TiltGoalBeyondDivergence", "tune --config @/tilt_goal_80.yaml", 2,
       "is not below the divergence limit simulation.divergence.max_tilt_deg = 80"},
      {"ObjectivesBesideGoals", "tune --config @/goals_list.yaml --objectives g1,g2", 2,
       "--objectives: the config lists its goals in tuning.goals"},
      {"PlantNamesTwice", "tune --config @/plants_twice.yaml", 2, "'a' is also the name of plants[0]"},
      {"PlantsAboveLimit", "tune --config @/plants_65.yaml", 2, "65 plants, more than the limit of 64"},
      {"PayloadsTrailingComma", "tune --payloads 0,0.1,", 2, "--payloads: expected comma-separated payloads >= 0 (kg), got ''"},
      {"PayloadsTwice", "tune --payloads 0,0.1,0.10", 2, "0.10 kg is listed twice"},
      {"PayloadsAboveLimit", "tune --payloads $(seq -s, 0 0.001 0.999)", 2, "1000 payloads, more than the limit of 64"},
      {"PayloadsBesidePlants", "tune --config @/plants_list.yaml --payloads 0,0.1", 2,
       "--payloads: the config already lists tuning.plants"},
      {"PayloadsBesidePayload", "tune --payloads 0,0.1 --payload 0.2", 2, "--payload: --payloads already sets"},
      {"WarmStartHeaderOnly", "tune --initial-population @/headeronly.csv", 2, "has a header but no gain rows"},
      {"WarmStartEmpty", "tune --initial-population ''", 2, "--initial-population: expected a gains CSV"},
      {"WarmStartEndlessFile", "tune --initial-population /dev/zero", 2, "is not a regular file"},
      // --- studies, select, compare, reflect, simulate (round 2)
      {"StudyNamedDot", "study @/study_dot.yaml", 2, "name: expected one folder name"},
      {"StudyNamedDotDot", "study @/study_dotdot.yaml", 2, "name: expected one folder name"},
      {"StudySameValueTwice", "study @/study_same_value.yaml", 2, "repeats the values of an earlier one"},
      {"StudyOverrideAlsoInGrid", "study @/study_override_and_grid.yaml", 2,
       "overrides.scenario.duration_s: the key is also varied by grid"},
      {"StudyMillionCases", "study @/study_million.yaml", 2, "more than 10000 groups of settings"},
      {"SelectMinimiseEmpty", "select --run @/a_folder --minimise ''", 2, "--minimise: expected a value"},
      {"SelectBadSummaryJson", "select --run @/bad_summary --accept-modified", 2, "summary.json': not valid JSON"},
      {"SimulateRunBadSummaryJson", "simulate --run @/bad_summary --row knee --accept-modified", 2,
       "summary.json': not valid JSON"},
      {"CompareMethodTwice", "compare --methods set4,set4", 2, "'set4' is listed twice"},
      {"ReflectWeightsEmpty", "learn reflect --weights ''", 2, "--weights: expected a value"},
      {"ReflectSeedMinusOne", "learn reflect --seed -1", 2, "expected a seed"},
      {"ReflectBetaNamedAsOption", "learn reflect --beta -1 1 1", 2, "--beta: expected"},
      {"ReflectGammaNamedAsOption", "learn reflect --gamma 2", 2, "--gamma: expected"},
      {"SimulateGravityZeroFlies", "simulate --config @/gravity0.yaml", 0, "goals not scored"},
  };
  return cases;
}

class BadInput : public ::testing::TestWithParam<Case> {};

TEST_P(BadInput, ExitCodeAndMessage) {
  const Case& c = GetParam();
  const sera::testing::CliRun run = sera::testing::Sera(Expand(c.args));
  EXPECT_FALSE(run.signaled) << run.output;
  EXPECT_EQ(run.exit_code, c.exit_code) << "sera " << c.args << "\n" << run.output;
  EXPECT_NE(run.output.find(c.fragment), std::string::npos)
      << "sera " << c.args << "\nexpected to contain: " << c.fragment << "\n" << run.output;
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// The YAML fuzzer's timeout input (tests/fuzz/corpus/yaml_config/): yaml-cpp
// 0.7's LoadAll looped for ever on a document starting with ',', allocating
// as it went. Run with a deadline and a memory cap, so a regression fails
// here instead of hanging the suite or filling the machine's memory.
TEST(BadInputRegression, YamlFuzzerTimeoutInputIsRefusedQuickly) {
  const std::string input = std::string(SERA_SOURCE_DIR) + "/tests/fuzz/corpus/yaml_config/timeout_loadall_lone_comma.yaml";
  ASSERT_TRUE(fs::exists(input)) << input;
  const fs::path out = Fixtures() / "timeout_out";
  // AddressSanitizer reserves terabytes of address space for its shadow
  // memory, so under the asan preset only the deadline applies.
#if defined(__SANITIZE_ADDRESS__)
  const std::string memory_cap;
#else
  const std::string memory_cap = "ulimit -v 4000000; ";
#endif
  const std::string command = memory_cap + "exec timeout -s KILL 60 " + std::string(SERA_BINARY) +
                              " simulate --config '" + input + "' --out '" + out.string() + "'";
  const sera::testing::CliRun run = sera::testing::RunShell(command);
  EXPECT_EQ(run.exit_code, 2) << "137 means killed at the 60 s deadline (the hang is back)\n" << run.output;
  EXPECT_NE(run.output.find("not valid YAML: no value can start with ',' (line 4, column 3)"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(out)) << "a refused config must not leave an output folder";
}

TEST(BadInputCatalogue, HoldsAtLeastSixtyCases) { EXPECT_GE(Cases().size(), 60u); }

}  // namespace
