#include "sera/solvers/indicators.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sera/solvers/benchmark_problems.h"
#include "sera/solvers/random_stream.h"

namespace sera::solvers {
namespace {

// Exact hypervolume by inclusion-exclusion over all subsets (small sets only).
double InclusionExclusion(const Eigen::MatrixXd& points, const Eigen::VectorXd& ref) {
  const int n = static_cast<int>(points.cols());
  double total = 0.0;
  for (unsigned mask = 1; mask < (1u << n); ++mask) {
    Eigen::VectorXd corner = Eigen::VectorXd::Constant(ref.size(), -std::numeric_limits<double>::infinity());
    int count = 0;
    for (int i = 0; i < n; ++i) {
      if (mask & (1u << i)) {
        corner = corner.cwiseMax(points.col(i));
        ++count;
      }
    }
    const double volume = (ref - corner).cwiseMax(0.0).prod();
    total += (count % 2 ? 1.0 : -1.0) * volume;
  }
  return total;
}

Eigen::MatrixXd RandomPoints(int m, int n, std::uint64_t seed) {
  RandomStream rng(seed, m, n);
  Eigen::MatrixXd p(m, n);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = rng.Uniform01();
  return p;
}

TEST(Hypervolume, HandCasesInTwoDimensions) {
  Eigen::MatrixXd front(2, 3);
  front << 1, 2, 3,
           3, 2, 1;
  EXPECT_DOUBLE_EQ(Hypervolume(front, Eigen::Vector2d(4, 4)), 6.0);
  // A dominated point, a duplicate, a point beyond the reference and one on
  // its boundary change nothing.
  Eigen::MatrixXd more(2, 7);
  more << 1, 2, 3, 3, 2, 5, 4,
          3, 2, 1, 3, 2, 0, 0;
  EXPECT_DOUBLE_EQ(Hypervolume(more, Eigen::Vector2d(4, 4)), 6.0);
  EXPECT_DOUBLE_EQ(Hypervolume(Eigen::MatrixXd(2, 0), Eigen::Vector2d(4, 4)), 0.0);
  Eigen::MatrixXd with_inf(2, 2);
  with_inf << 1, std::numeric_limits<double>::infinity(),
              1, 0;
  EXPECT_DOUBLE_EQ(Hypervolume(with_inf, Eigen::Vector2d(2, 2)), 1.0);
}

TEST(Hypervolume, HandCasesInOneAndThreeDimensions) {
  Eigen::MatrixXd one(1, 3);
  one << 0.5, 0.2, 2.0;
  EXPECT_DOUBLE_EQ(Hypervolume(one, Eigen::VectorXd::Constant(1, 1.0)), 0.8);
  Eigen::MatrixXd single(3, 1);
  single << 0, 0, 0;
  EXPECT_DOUBLE_EQ(Hypervolume(single, Eigen::Vector3d(1, 2, 3)), 6.0);
  Eigen::MatrixXd two(3, 2);
  two << 0, 1,
         0, 1,
         1, 0;
  // 2*2*1 + 1*1*2 - 1*1*1
  EXPECT_DOUBLE_EQ(Hypervolume(two, Eigen::Vector3d(2, 2, 2)), 5.0);
  const Eigen::Matrix3d unit = Eigen::Matrix3d::Identity();
  // 3 * 4 - 3 * 2 + 1
  EXPECT_DOUBLE_EQ(Hypervolume(unit, Eigen::Vector3d(2, 2, 2)), 7.0);
  EXPECT_DOUBLE_EQ(HypervolumeWfg(unit, Eigen::Vector3d(2, 2, 2)), 7.0);
}

TEST(Hypervolume, EqualsInclusionExclusionInThreeToFiveDimensions) {
  for (int m = 2; m <= 5; ++m) {
    for (int trial = 0; trial < 12; ++trial) {
      const int n = 1 + trial;
      Eigen::MatrixXd p = RandomPoints(m, n, 31 * trial + m);
      if (trial % 3 == 0) p = (p * 4.0).array().round() / 4.0;  // ties
      const Eigen::VectorXd ref = Eigen::VectorXd::Constant(m, 1.05);
      const double exact = InclusionExclusion(p, ref);
      EXPECT_NEAR(Hypervolume(p, ref), exact, 1e-12) << "m " << m << " n " << n;
      EXPECT_NEAR(HypervolumeWfg(p, ref), exact, 1e-12) << "m " << m << " n " << n;
    }
  }
}

TEST(Hypervolume, ThreeDimensionalSweepMatchesWfgOnLargerFronts) {
  Dtlz dtlz2(2, 3);
  const Eigen::MatrixXd front = dtlz2.SampleTrueFront(300);
  const Eigen::VectorXd ref = Eigen::Vector3d(1.1, 1.1, 1.1);
  EXPECT_NEAR(Hypervolume(front, ref), HypervolumeWfg(front, ref), 1e-12);
  const Eigen::MatrixXd cloud = RandomPoints(3, 200, 77);
  EXPECT_NEAR(Hypervolume(cloud, ref), HypervolumeWfg(cloud, ref), 1e-12);
}

TEST(Hypervolume, AgreesWithMonteCarloInThreeDimensions) {
  // 40 points on the unit sphere's orthant, reference (1.1, 1.1, 1.1).
  RandomStream rng(2024, 0, 0);
  Eigen::MatrixXd front(3, 40);
  for (int c = 0; c < 40; ++c) {
    Eigen::Vector3d v(rng.Uniform01(), rng.Uniform01(), rng.Uniform01());
    front.col(c) = v.normalized();
  }
  const Eigen::Vector3d ref(1.1, 1.1, 1.1);
  const double exact = Hypervolume(front, ref);
  const int samples = 400000;
  int inside = 0;
  for (int s = 0; s < samples; ++s) {
    const Eigen::Vector3d y(1.1 * rng.Uniform01(), 1.1 * rng.Uniform01(), 1.1 * rng.Uniform01());
    for (int c = 0; c < 40; ++c) {
      if ((front.col(c).array() <= y.array()).all()) {
        ++inside;
        break;
      }
    }
  }
  const double box = 1.1 * 1.1 * 1.1;
  const double p = static_cast<double>(inside) / samples;
  const double estimate = box * p;
  const double sigma = box * std::sqrt(p * (1.0 - p) / samples);
  EXPECT_NEAR(exact, estimate, 4.0 * sigma) << "sigma " << sigma;
  EXPECT_GT(exact, 0.3);
}

TEST(Hypervolume, RejectsNaNAndMismatchedReference) {
  Eigen::MatrixXd p(2, 1);
  p << std::nan(""), 0.0;
  EXPECT_THROW(Hypervolume(p, Eigen::Vector2d(1, 1)), std::invalid_argument);
  EXPECT_THROW(Hypervolume(Eigen::MatrixXd::Zero(2, 1), Eigen::Vector3d(1, 1, 1)), std::invalid_argument);
  EXPECT_THROW(Hypervolume(Eigen::MatrixXd::Zero(2, 1), Eigen::Vector2d(1, std::nan(""))),
               std::invalid_argument);
}

TEST(InvertedGenerationalDistance, HandCase) {
  Eigen::MatrixXd approximation(2, 2);
  approximation << 0, 1,
                   1, 0;
  Eigen::MatrixXd reference(2, 3);
  reference << 0, 0.5, 1,
               1, 0.5, 0;
  EXPECT_NEAR(InvertedGenerationalDistance(approximation, reference), std::sqrt(0.5) / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(InvertedGenerationalDistance(reference, reference), 0.0);
  EXPECT_THROW(InvertedGenerationalDistance(Eigen::MatrixXd(2, 0), reference), std::invalid_argument);
  EXPECT_THROW(InvertedGenerationalDistance(Eigen::MatrixXd::Zero(3, 1), reference), std::invalid_argument);
}

TEST(Spread, HandCasesTwoObjectives) {
  Eigen::MatrixXd line(2, 5);
  line << 0, 0.25, 0.5, 0.75, 1,
          1, 0.75, 0.5, 0.25, 0;
  EXPECT_NEAR(Spread(line, line), 0.0, 1e-15);
  Eigen::MatrixXd uneven(2, 3);
  uneven << 0, 0.1, 1,
            1, 0.9, 0;
  EXPECT_NEAR(Spread(uneven, line), 0.8, 1e-12);
  Eigen::MatrixXd short_of_extreme(2, 3);
  short_of_extreme << 1, 0.1, 0.5,
                      0, 0.9, 0.5;
  EXPECT_NEAR(Spread(short_of_extreme, line), 0.2, 1e-12);
}

TEST(Spread, EvenLatticeHasZeroGeneralisedSpreadInThreeObjectives) {
  const Eigen::MatrixXd lattice = SimplexLattice(3, 4);
  EXPECT_NEAR(Spread(lattice, lattice), 0.0, 1e-12);
  Eigen::MatrixXd clustered = lattice;
  clustered.col(0) = clustered.col(1) * 0.999 + clustered.col(2) * 0.001;
  EXPECT_GT(Spread(clustered, lattice), 0.05);
}

TEST(KneePointIndex, PicksTheLargestDistanceToTheExtremeLine) {
  Eigen::MatrixXd front(2, 4);
  front << 0, 0.2, 0.5, 1,
           1, 0.3, 0.2, 0;
  EXPECT_EQ(KneePointIndex(front), 1);
  // Normalisation makes the choice independent of objective scales.
  Eigen::MatrixXd scaled = front;
  scaled.row(1) *= 1000.0;
  scaled.row(0) = scaled.row(0).array() * 0.01 + 7.0;
  EXPECT_EQ(KneePointIndex(scaled), 1);
  EXPECT_EQ(KneePointIndex(front.leftCols(1)), 0);
}

TEST(KneePointIndex, ThreeObjectivesUsesTheExtremeHyperplane) {
  Eigen::MatrixXd front(3, 5);
  front << 1, 0, 0, 0.4, 0.2,
           0, 1, 0, 0.4, 0.2,
           0, 0, 1, 0.1, 0.2;
  EXPECT_EQ(KneePointIndex(front), 4);
}

TEST(NonDominatedIndices, KeepsDuplicatesDropsDominated) {
  Eigen::MatrixXd p(2, 5);
  p << 0, 1, 1, 2, 0,
       1, 0, 0, 2, 1;
  EXPECT_EQ(NonDominatedIndices(p), (std::vector<int>{0, 1, 2, 4}));
}

}  // namespace
}  // namespace sera::solvers
