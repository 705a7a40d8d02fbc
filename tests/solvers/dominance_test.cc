#include "sera/solvers/dominance.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "sera/solvers/random_stream.h"

namespace sera::solvers {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Reference ranking: peel off the set of points that nothing left
// constraint-dominates, by brute force over all pairs.
std::vector<int> BruteForceRanks(const Eigen::MatrixXd& f, const Eigen::VectorXd& cv) {
  const int n = static_cast<int>(f.cols());
  std::vector<int> rank(n, -1);
  int assigned = 0;
  for (int front = 0; assigned < n; ++front) {
    std::vector<int> current;
    for (int i = 0; i < n; ++i) {
      if (rank[i] >= 0) continue;
      bool dominated = false;
      for (int j = 0; j < n && !dominated; ++j) {
        if (j == i || rank[j] >= 0) continue;
        const double vi = cv.size() ? cv[i] : 0.0;
        const double vj = cv.size() ? cv[j] : 0.0;
        dominated = ConstrainedDominates(f.col(j), vj, f.col(i), vi);
      }
      if (!dominated) current.push_back(i);
    }
    for (int i : current) rank[i] = front;
    assigned += static_cast<int>(current.size());
  }
  return rank;
}

// Random points on a coarse integer grid (many ties) with some exact
// duplicates and, optionally, violations drawn from a few repeated values.
void RandomSet(int m, int n, int levels, bool constrained, std::uint64_t seed, Eigen::MatrixXd* f,
               Eigen::VectorXd* cv) {
  RandomStream rng(seed, 1, 2);
  f->resize(m, n);
  for (int c = 0; c < n; ++c) {
    if (c > 0 && rng.Uniform01() < 0.15) {
      f->col(c) = f->col(static_cast<int>(rng.UniformInt(c)));
      continue;
    }
    for (int r = 0; r < m; ++r) (*f)(r, c) = static_cast<double>(rng.UniformInt(levels));
  }
  if (!constrained) {
    cv->resize(0);
    return;
  }
  const double values[] = {0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 2.5, kInf};
  cv->resize(n);
  for (int c = 0; c < n; ++c) (*cv)[c] = values[rng.UniformInt(8)];
}

void ExpectSortsMatchBruteForce(int m) {
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial * 5;
    const int levels = 2 + trial % 7;
    Eigen::MatrixXd f;
    Eigen::VectorXd cv;
    RandomSet(m, n, levels, trial % 2 == 1, 100 * m + trial, &f, &cv);
    const std::vector<int> expected = BruteForceRanks(f, cv);
    const NonDominatedSorting fast = NonDominatedSort(f, cv);
    const NonDominatedSorting deb = DebNonDominatedSort(f, cv);
    ASSERT_EQ(fast.rank, expected) << "m = " << m << ", trial " << trial;
    ASSERT_EQ(deb.rank, expected) << "m = " << m << ", trial " << trial;
    // fronts lists each point once, in ascending index.
    std::size_t total = 0;
    for (std::size_t r = 0; r < fast.fronts.size(); ++r) {
      ASSERT_FALSE(fast.fronts[r].empty());
      for (std::size_t k = 0; k < fast.fronts[r].size(); ++k) {
        EXPECT_EQ(fast.rank[fast.fronts[r][k]], static_cast<int>(r));
        if (k > 0) {
          EXPECT_LT(fast.fronts[r][k - 1], fast.fronts[r][k]);
        }
      }
      total += fast.fronts[r].size();
    }
    EXPECT_EQ(total, static_cast<std::size_t>(n));
  }
}

TEST(NonDominatedSort, MatchesBruteForceWithTiesAndDuplicatesTwoObjectives) {
  ExpectSortsMatchBruteForce(2);
}

TEST(NonDominatedSort, MatchesBruteForceWithTiesAndDuplicatesThreeObjectives) {
  ExpectSortsMatchBruteForce(3);
}

TEST(NonDominatedSort, MatchesBruteForceWithTiesAndDuplicatesFiveObjectives) {
  ExpectSortsMatchBruteForce(5);
}

TEST(NonDominatedSort, MatchesBruteForceOnContinuousLargerSets) {
  for (int m : {1, 2, 3, 4}) {
    RandomStream rng(7, m, 0);
    Eigen::MatrixXd f(m, 400);
    for (Eigen::Index i = 0; i < f.size(); ++i) f.data()[i] = rng.Uniform01();
    EXPECT_EQ(NonDominatedSort(f).rank, BruteForceRanks(f, Eigen::VectorXd())) << "m = " << m;
  }
}

TEST(NonDominatedSort, HandCaseTwoObjectives) {
  Eigen::MatrixXd f(2, 6);
  // Front 0: (1,4), (2,2), (4,1), and the duplicate (2,2); front 1: (3,3);
  // front 2: (4,4).
  f << 1, 2, 3, 4, 4, 2,
       4, 2, 3, 1, 4, 2;
  const NonDominatedSorting s = NonDominatedSort(f);
  EXPECT_EQ(s.rank, (std::vector<int>{0, 0, 1, 0, 2, 0}));
  EXPECT_EQ(s.fronts[0], (std::vector<int>{0, 1, 3, 5}));
}

TEST(NonDominatedSort, InfeasiblePointsFollowInOrderOfViolation) {
  Eigen::MatrixXd f(2, 5);
  f << 0, 5, 0, 0, 9,
       0, 5, 0, 0, 9;
  Eigen::VectorXd cv(5);
  cv << 1.0, 0.0, 0.5, kInf, 0.0;
  const NonDominatedSorting s = NonDominatedSort(f, cv);
  // Feasible (5,5) and (9,9): ranks 0 and 1; then CV 0.5, 1.0, inf.
  EXPECT_EQ(s.rank, (std::vector<int>{3, 0, 2, 4, 1}));
}

TEST(NonDominatedSort, RejectsNaNAndWrongViolationSize) {
  Eigen::MatrixXd f(2, 2);
  f << 0, std::nan(""), 1, 1;
  EXPECT_THROW(NonDominatedSort(f), std::invalid_argument);
  Eigen::MatrixXd ok(2, 2);
  ok << 0, 1, 1, 0;
  EXPECT_THROW(NonDominatedSort(ok, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(NonDominatedSort(ok, Eigen::Vector2d(-1.0, 0.0)), std::invalid_argument);
  // NaN objectives of an infeasible point are never compared: allowed.
  Eigen::VectorXd cv(2);
  cv << 0.0, 1.0;
  EXPECT_NO_THROW(NonDominatedSort(f, cv));
}

TEST(ConstrainedDomination, FollowsDebsThreeRules) {
  const Eigen::Vector2d good(0.0, 0.0);
  const Eigen::Vector2d bad(5.0, 5.0);
  // (i) feasible beats infeasible whatever the objectives.
  EXPECT_TRUE(ConstrainedDominates(bad, 0.0, good, 0.1));
  EXPECT_FALSE(ConstrainedDominates(good, 0.1, bad, 0.0));
  // (ii) both infeasible: smaller violation wins, equal violation: neither.
  EXPECT_TRUE(ConstrainedDominates(bad, 0.2, good, 0.3));
  EXPECT_FALSE(ConstrainedDominates(good, 0.3, bad, 0.2));
  EXPECT_FALSE(ConstrainedDominates(good, 0.3, bad, 0.3));
  EXPECT_TRUE(ConstrainedDominates(bad, 1.0, good, kInf));
  // (iii) both feasible: Pareto dominance.
  EXPECT_TRUE(ConstrainedDominates(good, 0.0, bad, 0.0));
  EXPECT_FALSE(ConstrainedDominates(bad, 0.0, good, 0.0));
  EXPECT_FALSE(ConstrainedDominates(good, 0.0, good, 0.0));
  EXPECT_FALSE(ConstrainedDominates(Eigen::Vector2d(0, 1), 0.0, Eigen::Vector2d(1, 0), 0.0));
}

TEST(Dominates, NeedsOneStrictlyBetterObjective) {
  EXPECT_TRUE(Dominates(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 4)));
  EXPECT_FALSE(Dominates(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 3)));
  EXPECT_FALSE(Dominates(Eigen::Vector3d(1, 2, 5), Eigen::Vector3d(1, 3, 4)));
}

TEST(CrowdingDistance, HandCaseFourPoints) {
  // Sorted by f1: (0,4), (1,2), (2,1), (4,0); ranges 4 and 4.
  Eigen::MatrixXd f(2, 4);
  f << 2, 0, 4, 1,
       1, 4, 0, 2;
  const Eigen::VectorXd d = CrowdingDistance(f, {0, 1, 2, 3});
  EXPECT_EQ(d[1], kInf);
  EXPECT_EQ(d[2], kInf);
  // (1,2): (2 - 0)/4 + (4 - 1)/4; (2,1): (4 - 1)/4 + (2 - 0)/4.
  EXPECT_DOUBLE_EQ(d[3], 0.5 + 0.75);
  EXPECT_DOUBLE_EQ(d[0], 0.75 + 0.5);
}

TEST(CrowdingDistance, HandCaseUnevenThreeObjectivesAndSubsetFront) {
  Eigen::MatrixXd f(3, 6);
  // Columns 1, 3, 4, 5 form the front; 0 and 2 are ignored.
  f << 99, 0, 99, 1, 3, 10,
       99, 10, 99, 5, 4, 0,
       99, 2, 99, 0, 8, 4;
  const Eigen::VectorXd d = CrowdingDistance(f, {1, 3, 4, 5});
  // f1 order 1,3,4,5 (range 10): interior 3: (3-0)/10, 4: (10-1)/10.
  // f2 order 5,4,3,1 (range 10): interior 4: (5-0)/10, 3: (10-4)/10.
  // f3 order 3,1,5,4 (range 8): boundaries 3 and 4 -> both infinite.
  EXPECT_EQ(d[0], kInf);  // point 1: f1 and f2 boundary
  EXPECT_EQ(d[1], kInf);  // point 3: f3 boundary
  EXPECT_EQ(d[2], kInf);  // point 4: f3 boundary
  EXPECT_EQ(d[3], kInf);  // point 5: f1 and f2 boundary
  // Point 5 is interior in f3 only: check a front where it must be finite.
  const Eigen::VectorXd e = CrowdingDistance(f.topRows(2), {1, 3, 4, 5});
  EXPECT_DOUBLE_EQ(e[1], 0.3 + 0.6);  // point 3
  EXPECT_DOUBLE_EQ(e[2], 0.9 + 0.5);  // point 4
}

TEST(CrowdingDistance, SmallFrontsAndFlatObjectivesAreInfiniteOrSkipped) {
  Eigen::MatrixXd f(2, 3);
  f << 1, 2, 3,
       5, 5, 5;
  EXPECT_EQ(CrowdingDistance(f, {0, 2}), Eigen::Vector2d(kInf, kInf));
  const Eigen::VectorXd d = CrowdingDistance(f, {0, 1, 2});
  EXPECT_DOUBLE_EQ(d[1], (3.0 - 1.0) / 2.0);  // f2 has zero range and adds nothing
}

}  // namespace
}  // namespace sera::solvers
