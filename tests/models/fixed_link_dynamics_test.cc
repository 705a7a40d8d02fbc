// The fixed-size right-hand side equals the generic AerialManipulator<double>
// acceleration for every supported link count, with and without a payload.
#include "sera/models/fixed_link_dynamics.h"

#include <random>

#include <gtest/gtest.h>

#include "sera/models/aerial_manipulator.h"

namespace sera::models {
namespace {

TEST(FixedLinkDynamics, EqualsTheGenericAccelerationForOneToSixLinks) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), input(-5.0, 5.0);
  for (int n = 1; n <= kMaxLinks; ++n) {
    for (double payload : {0.0, 0.3}) {
      AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
      p.links.resize(n);
      for (int i = 0; i < n; ++i) p.links[i].length_m = 0.05 + 0.02 * i;
      p.payload_kg = payload;
      const AerialManipulator<double> generic(p);
      const FixedLinkDynamics fixed(p);
      ASSERT_EQ(fixed.num_links(), n);
      for (int trial = 0; trial < 20; ++trial) {
        VectorQ<double> q(6 + n), qd(6 + n);
        VectorW<double> w(4 + n);
        for (int i = 0; i < 6 + n; ++i) {
          q[i] = angle(rng);
          qd[i] = rate(rng);
        }
        for (int i = 0; i < 4 + n; ++i) w[i] = input(rng);
        w[0] += 30.0;  // thrust around hover
        const VectorQ<double> expected = generic.Acceleration(q, qd, w);
        VectorQ<double> got(6 + n);
        fixed.Acceleration(q.data(), qd.data(), w.data(), got.data());
        EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, expected.cwiseAbs().maxCoeff()))
            << n << " links, payload " << payload;
      }
    }
  }
}

}  // namespace
}  // namespace sera::models
