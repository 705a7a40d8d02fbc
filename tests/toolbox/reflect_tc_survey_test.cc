// The TC survey (toolbox/jobs/reflect_tc_survey.h, issue 23 item 2): the
// separation table on hand-made flights, and seeded flights identical for
// any thread count.
#include "sera/toolbox/jobs/reflect_tc_survey.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace sera::toolbox {
namespace {

TcSurveyFlight Hand(double tc, bool good) {
  TcSurveyFlight f;
  f.tc = tc;
  f.good = good;
  return f;
}

TEST(TcSeparation, CountsEveryCellOfTheConfusionTable) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<TcSurveyFlight> flights = {Hand(0.01, true), Hand(0.5, true), Hand(0.9, true),
                                               Hand(0.2, false), Hand(500, false), Hand(inf, false)};
  const TcSeparation s = SeparateByThreshold(flights, 0.7);
  EXPECT_EQ(s.good_below, 2);
  EXPECT_EQ(s.good_above, 1);
  EXPECT_EQ(s.bad_below, 1);
  EXPECT_EQ(s.bad_above, 2);
  EXPECT_EQ(s.crashed, 1);
  EXPECT_EQ(s.distinct_finite, 5);
  EXPECT_DOUBLE_EQ(s.accuracy(), 4.0 / 6.0);
}

TEST(TcSurvey, SeededFlightsDoNotDependOnTheThreadCount) {
  TcSurveySettings s;
  s.flights = 8;
  s.task.duration_s = 12.0;
  s.seed = 4;
  s.threads = 1;
  const TcSurveyResult one = RunTcSurvey(s);
  s.threads = 2;
  const TcSurveyResult two = RunTcSurvey(s);
  ASSERT_EQ(one.flights.size(), 8u);
  for (std::size_t i = 0; i < one.flights.size(); ++i) {
    const TcSurveyFlight& a = one.flights[i];
    const TcSurveyFlight& b = two.flights[i];
    EXPECT_EQ(a.payload_kg, b.payload_kg);
    EXPECT_EQ(a.schedule, b.schedule);
    EXPECT_TRUE(a.tc == b.tc || (std::isinf(a.tc) && std::isinf(b.tc))) << i;
    EXPECT_EQ(a.good, b.good);
    // The label never calls a failed flight good, whatever its TC.
    if (a.execution.outcome.crashed) {
      EXPECT_FALSE(a.good);
    }
    EXPECT_EQ(a.candidate_tc.size(), s.bands_m.size() * s.ramps.size());
  }
  s.flights = 0;
  EXPECT_THROW(RunTcSurvey(s), std::invalid_argument);
}

}  // namespace
}  // namespace sera::toolbox
