// alpha against failure (toolbox/jobs/reflect_alpha_roc.h, issue 23 item 3):
// the confusion table on hand samples whose alpha is known, and a bad
// calibration split named.
#include "sera/toolbox/jobs/reflect_alpha_roc.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "sera/learning/necessity_degree.h"

namespace sera::toolbox {
namespace {

// A level flight with CoG change `cog` (m) and a complete move.
AlphaSample Sample(int run, double cog, bool fails) {
  AlphaSample x;
  x.run = run;
  x.reading.cog_change_m = cog;
  x.reading.end_effector_change_m = 0.1848;
  x.fails = fails;
  return x;
}

TEST(AlphaRoc, ConfusionCountsAlphaAboveTheThresholdAgainstFailure) {
  // dCQ_e 0.15, no tilt: alpha = sigma(-2 + (cog - 0.15)/0.15 + 0.01/0.1848): cog 0 gives
  // sigma(-2.946) = 0.0499, cog 0.3 gives sigma(-0.946) = 0.280.
  const std::vector<AlphaSample> s = {Sample(0, 0.0, false), Sample(0, 0.3, true), Sample(0, 0.0, true),
                                      Sample(0, 0.3, false), Sample(1, 0.3, true)};
  const Confusion c = ConfusionOf(s, learning::NecessityDegreeParameters{}, 0.15, 0.25, 0, 1);
  EXPECT_EQ(c.true_positive, 1);
  EXPECT_EQ(c.false_negative, 1);
  EXPECT_EQ(c.false_positive, 1);
  EXPECT_EQ(c.true_negative, 1);
  EXPECT_DOUBLE_EQ(c.tpr(), 0.5);
  EXPECT_DOUBLE_EQ(c.fpr(), 0.5);
  // Above 0.280 nothing is predicted to fail; run 1 is outside [0, 1).
  const Confusion none = ConfusionOf(s, learning::NecessityDegreeParameters{}, 0.15, 0.29, 0, 1);
  EXPECT_EQ(none.true_positive + none.false_positive, 0);
  EXPECT_EQ(ConfusionOf(s, learning::NecessityDegreeParameters{}, 0.15, 0.25, 1, 2).true_positive, 1);
}

TEST(AlphaRoc, BadSplitNamesTheOption) {
  AlphaRocSettings s;
  s.runs = 4;
  s.calibration_runs = 4;  // nothing held out
  try {
    s.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--roc-calibration-runs"), std::string::npos);
  }
  s.calibration_runs = 2;
  s.payloads = {0.1, -0.1};
  EXPECT_THROW(s.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace sera::toolbox
