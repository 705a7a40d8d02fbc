// The structured right-hand side equals the generic AerialManipulator<double>
// (dense M, C q', G and a (6 + n) Cholesky) for every supported link count,
// with and without a payload, links of different lengths, masses and inertias.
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
      for (int i = 0; i < n; ++i) {
        p.links[i].length_m = 0.05 + 0.02 * i;
        p.links[i].mass_kg = 0.1 + 0.03 * i;
        p.links[i].inertia_diag_kgm2 = Eigen::Vector3d(0.002 + 0.001 * i, 0.003, 0.004 + 0.0005 * i);
      }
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

TEST(FixedLinkDynamics, InverseDynamicsIsTheGenericMassMatrixCoriolisAndGravity) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), acceleration(-20.0, 20.0);
  for (int n = 1; n <= kMaxLinks; ++n) {
    for (double payload : {0.0, 0.25}) {
      AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
      p.links.resize(n);
      for (int i = 0; i < n; ++i) p.links[i].mass_kg = 0.08 + 0.04 * i;
      p.payload_kg = payload;
      const AerialManipulator<double> generic(p);
      const FixedLinkDynamics fixed(p);
      for (int trial = 0; trial < 20; ++trial) {
        VectorQ<double> q(6 + n), qd(6 + n), qdd(6 + n);
        for (int i = 0; i < 6 + n; ++i) {
          q[i] = angle(rng);
          qd[i] = rate(rng);
          qdd[i] = acceleration(rng);
        }
        DynamicsTerms<double> terms;
        generic.ComputeTerms(q, qd, &terms);
        const VectorQ<double> expected = terms.mass * qdd + terms.coriolis + terms.gravity;
        VectorQ<double> got(6 + n);
        fixed.InverseDynamics(q.data(), qd.data(), qdd.data(), got.data());
        EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, expected.cwiseAbs().maxCoeff()))
            << n << " links, payload " << payload;
      }
    }
  }
}

}  // namespace
}  // namespace sera::models
