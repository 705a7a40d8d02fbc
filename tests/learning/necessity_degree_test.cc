// The necessity degree (2.1) on hand cases, the new-situation decision and
// the maximum-episodes rule (2.6).
#include "sera/learning/necessity_degree.h"

#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

#include <gtest/gtest.h>

namespace sera::learning {
namespace {

constexpr double kPi = 3.14159265358979323846;
TEST(NecessityDegree, FloorForACompleteMoveIsTheSeedsSmallestAlpha) {
  NecessityDegreeParameters p;
  const double de = 0.1848;
  // x = -1 - 1 - 1 + 0.01/0.1848 by hand.
  const double x = -3.0 + 0.01 / de;
  EXPECT_NEAR(NecessityDegree({0.0, 0.0, 0.0, de}, p), 1.0 / (1.0 + std::exp(-x)), 1e-15);
  EXPECT_NEAR(NecessityDegree({0.0, 0.0, 0.0, de}, p), 0.0499, 5e-5);
  // The seed's 0.05 (0.25 kg on its own policy, L324).
  EXPECT_NEAR(NecessityDegree({0.0, 0.0, 0.0, de}, p), 0.05, 1e-3);
}

TEST(NecessityDegree, ReproducesTheSeedsPairAtOneTenthKilogram) {
  // ΔC_Q = 0.029 m, no tilt, complete move: 0.060 with ΔC_Qe 0.15, 0.086 with 0.05.
  NecessityDegreeParameters loose, strict;
  strict.cog_change_e_m = 0.05;
  const SituationReading r{0.0, 0.0, 0.029, 0.1848};
  EXPECT_NEAR(NecessityDegree(r, loose), 0.0599, 1e-4);
  EXPECT_NEAR(NecessityDegree(r, strict), 0.0858, 1e-4);
  EXPECT_GT(NecessityDegree(r, strict), NecessityDegree(r, loose));
}

TEST(NecessityDegree, NoEndEffectorMoveGivesExactlyOne) {
  NecessityDegreeParameters p;
  EXPECT_EQ(NecessityDegree({0.0, 0.0, 0.0, 0.0}, p), 1.0);
  EXPECT_EQ(NecessityArgument({0.0, 0.0, 0.0, 0.0}, p), std::numeric_limits<double>::infinity());
}

TEST(NecessityDegree, EveryCriterionAtItsCriticalValueGivesSigmoidOfOne) {
  NecessityDegreeParameters p;
  const SituationReading r{kPi / 3, kPi / 3, 0.15, 0.01};
  EXPECT_NEAR(NecessityDegree(r, p), 0.7310585786, 1e-9);
}

TEST(NecessityDegree, OneCriterionAtCriticalGivesOnlyAboutPointOneTwo) {
  // A31: one criterion at its critical value and the rest at zero.
  NecessityDegreeParameters p;
  EXPECT_NEAR(NecessityDegree({kPi / 3, 0.0, 0.0, 0.1848}, p),
              1.0 / (1.0 + std::exp(2.0 - 0.01 / 0.1848)), 1e-12);
  EXPECT_LT(NecessityDegree({kPi / 3, 0.0, 0.0, 0.1848}, p), 0.13);
}

TEST(NecessityDegree, RawSiNormalisationHasTheHigherFloor) {
  NecessityDegreeParameters p;
  p.normalisation = NecessityNormalisation::kRawSi;
  const double x = -kPi / 3 - kPi / 3 - 0.15 + 0.01 / 0.1848;
  EXPECT_NEAR(NecessityDegree({0.0, 0.0, 0.0, 0.1848}, p), 1.0 / (1.0 + std::exp(-x)), 1e-15);
  EXPECT_NEAR(NecessityDegree({0.0, 0.0, 0.0, 0.1848}, p), 0.10, 5e-3);
}

TEST(NecessityDegree, WeightsScaleTheirTerms) {
  NecessityDegreeParameters p;
  p.a = {0.0, 0.0, 2.0, 0.0};
  EXPECT_NEAR(NecessityArgument({1.0, 1.0, 0.3, 0.5}, p), 2.0 * (0.3 - 0.15) / 0.15, 1e-15);
}

TEST(NecessityDegree, GrowsWithEveryDeviationAndFallsWithEndEffectorTravel) {
  NecessityDegreeParameters p;
  const SituationReading base{0.1, 0.1, 0.05, 0.1};
  const double a0 = NecessityDegree(base, p);
  EXPECT_GT(NecessityDegree({0.2, 0.1, 0.05, 0.1}, p), a0);
  EXPECT_GT(NecessityDegree({0.1, 0.2, 0.05, 0.1}, p), a0);
  EXPECT_GT(NecessityDegree({0.1, 0.1, 0.06, 0.1}, p), a0);
  EXPECT_LT(NecessityDegree({0.1, 0.1, 0.05, 0.2}, p), a0);
}

TEST(NecessityDegree, BadInputThrowsNamingTheField) {
  NecessityDegreeParameters p;
  p.alpha_threshold = 1.5;
  try {
    NecessityDegree({0, 0, 0, 0.1}, p);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("alpha_threshold"), std::string::npos) << e.what();
  }
  p = {};
  p.alpha_threshold = -0.1;
  EXPECT_THROW(NecessityDegree({0, 0, 0, 0.1}, p), std::invalid_argument);
  p = {};
  p.a[2] = -1.0;
  EXPECT_THROW(NecessityDegree({0, 0, 0, 0.1}, p), std::invalid_argument);
  p = {};
  p.cog_change_e_m = 0.0;
  EXPECT_THROW(NecessityDegree({0, 0, 0, 0.1}, p), std::invalid_argument);
  p = {};
  EXPECT_THROW(NecessityDegree({0, 0, -0.01, 0.1}, p), std::invalid_argument);
  EXPECT_THROW(NecessityDegree({std::nan(""), 0, 0, 0.1}, p), std::invalid_argument);
  EXPECT_THROW(ParseNecessityNormalisation("n2", "--normalisation"), std::invalid_argument);
  EXPECT_EQ(ParseNecessityNormalisation("raw", "x"), NecessityNormalisation::kRawSi);
}

TEST(IsNewSituation, IsStrictlyAboveTheThreshold) {
  EXPECT_TRUE(IsNewSituation(0.51, 0.5));
  EXPECT_FALSE(IsNewSituation(0.5, 0.5));
  EXPECT_FALSE(IsNewSituation(0.06, 0.5));
}

TEST(MaxEpisodes, FollowsEquationTwoSix) {
  EXPECT_EQ(MaxEpisodes(0.84, 10000, 2.0, 0.5), 26800);
  EXPECT_EQ(MaxEpisodes(1.0, 10000, 2.0, 0.5), 30000);
  EXPECT_EQ(MaxEpisodes(0.41, 10000, 2.0, 0.3), 18200);
  EXPECT_EQ(MaxEpisodes(0.55, 10000, 2.0, 0.5), 21000);
  // Not new: the initial budget "just in case" (L177), also at equality.
  EXPECT_EQ(MaxEpisodes(0.41, 10000, 2.0, 0.5), 10000);
  EXPECT_EQ(MaxEpisodes(0.5, 10000, 2.0, 0.5), 10000);
  // A scaled budget rounds to the nearest episode: 500 (1 + 2 0.84) = 1340.
  EXPECT_EQ(MaxEpisodes(0.84, 500, 2.0, 0.5), 1340);
  EXPECT_EQ(MaxEpisodes(0.9, 10000, 0.0, 0.5), 10000);
}

TEST(MaxEpisodes, BadInputThrows) {
  EXPECT_THROW(MaxEpisodes(0.5, 0, 2.0, 0.5), std::invalid_argument);
  EXPECT_THROW(MaxEpisodes(0.5, 10, -1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(MaxEpisodes(1.5, 10, 2.0, 0.5), std::invalid_argument);
  EXPECT_THROW(MaxEpisodes(0.5, 10, 2.0, 2.0), std::invalid_argument);
}

}  // namespace
}  // namespace sera::learning
