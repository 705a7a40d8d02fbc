// The structured right-hand side equals the generic AerialManipulator<double>
// (dense M, C q', G and a (6 + n) Cholesky) for every supported link count,
// with and without a payload, links of different lengths, masses and inertias.
#include "sera/models/fixed_link_dynamics.h"

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sera/models/aerial_manipulator.h"
#include "sera/models/fixed_link_lanes.h"

namespace sera::models {
namespace {

// The lanes a kernel over the first `count` of `lanes` writes, batches of
// `width`: whole batches up to count, then, past the last whole batch, the
// lanes one by one (so up to count).
int EvaluatedLanes(int count, int lanes, int width) {
  const int whole = (lanes / width) * width;  // lanes in whole batches
  return count <= whole ? (count + width - 1) / width * width : count;
}

// The lanes FixedLinkDynamics' entry points write for the first `count` of
// `lanes`: the widest set's batches, except that lanes past its last whole
// batch that fit one batch of lanes::Tail() (and that batch within `lanes`)
// go through it (fixed_link_lanes.h).
int EvaluatedLanesOfEntryPoints(int count, int lanes) {
  const int width = FixedLinkDynamics::LaneWidth(), rest = count % width, whole = count - rest;
  const lanes::InstructionSet* tail = lanes::Tail();
  if (tail && rest > 0 && rest <= tail->width && whole + tail->width <= lanes) return whole + tail->width;
  return EvaluatedLanes(count, lanes, width);
}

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

// Lanes: several states side by side through SIMD batches are bit-identical
// to the one-at-a-time path, in every instruction set this CPU runs, for a
// lane count that is not a multiple of any batch (so a scalar remainder too).
TEST(FixedLinkDynamics, LanesAreBitIdenticalToTheScalarPathInEveryInstructionSet) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), input(-5.0, 5.0);
  constexpr int kLanes = 19;
  const std::vector<lanes::InstructionSet> sets = lanes::Available();
  ASSERT_FALSE(sets.empty());
  EXPECT_STREQ(FixedLinkDynamics::LaneInstructionSet(), sets.back().name);
  for (int n = 1; n <= kMaxLinks; ++n) {
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    p.links.back().length_m *= 1.3;
    p.payload_kg = 0.2;
    const FixedLinkDynamics dynamics(p);
    const int d = 6 + n, m = 4 + n;
    std::vector<double> q(d * kLanes), qd(d * kLanes), w(m * kLanes), qdd(d * kLanes);
    for (auto& v : q) v = angle(rng);
    for (auto& v : qd) v = rate(rng);
    for (auto& v : w) v = input(rng);
    for (int l = 0; l < kLanes; ++l) w[l] += 30.0;  // thrust around hover
    for (const lanes::InstructionSet& set : sets) {
      std::fill(qdd.begin(), qdd.end(), 0.0);
      set.kernel(p, dynamics.points().data(), static_cast<int>(dynamics.points().size()), q.data(), qd.data(),
                 w.data(), qdd.data(), kLanes, kLanes, nullptr);
      for (int l = 0; l < kLanes; ++l) {
        std::vector<double> q1(d), qd1(d), w1(m), qdd1(d);
        for (int i = 0; i < d; ++i) q1[i] = q[i * kLanes + l], qd1[i] = qd[i * kLanes + l];
        for (int i = 0; i < m; ++i) w1[i] = w[i * kLanes + l];
        dynamics.Acceleration(q1.data(), qd1.data(), w1.data(), qdd1.data());
        for (int i = 0; i < d; ++i)
          ASSERT_EQ(qdd[i * kLanes + l], qdd1[i]) << set.name << ", " << n << " links, lane " << l << ", q''" << i;
      }
    }
  }
}

// The inverse dynamics in lanes (the computed-torque controllers of many
// flights at their sample together) against the scalar path, lane by lane, in
// every instruction set, for 19 lanes (whole batches and a remainder) and for
// the first `count` only, with a payload and 1..6 links; a lane that is not
// among the first count is left as it was.
TEST(FixedLinkDynamics, InverseDynamicsInLanesIsBitIdenticalToTheScalarPath) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), acceleration(-5.0, 5.0);
  constexpr int kLanes = 19;
  constexpr double kUntouched = 12345.0;
  for (int n = 1; n <= kMaxLinks; ++n) {
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    p.links.front().mass_kg *= 1.7;
    p.payload_kg = 0.3;
    const FixedLinkDynamics dynamics(p);
    const int d = 6 + n;
    std::vector<double> q(d * kLanes), qd(d * kLanes), qdd(d * kLanes);
    for (auto& v : q) v = angle(rng);
    for (auto& v : qd) v = rate(rng);
    for (auto& v : qdd) v = acceleration(rng);
    for (const lanes::InstructionSet& set : lanes::Available()) {
      for (int count : {1, 5, 8, 16, kLanes}) {
        std::vector<double> force(d * kLanes, kUntouched), s(3 * kLanes, kUntouched), c(3 * kLanes, kUntouched);
        set.inverse_dynamics_lanes(p, dynamics.points().data(), static_cast<int>(dynamics.points().size()), q.data(),
                                   qd.data(), qdd.data(), force.data(), s.data(), c.data(), kLanes, count, nullptr);
        const int evaluated = EvaluatedLanes(count, kLanes, set.width);
        for (int l = 0; l < kLanes; ++l) {
          std::vector<double> q1(d), qd1(d), qdd1(d), force1(d);
          for (int i = 0; i < d; ++i) q1[i] = q[i * kLanes + l], qd1[i] = qd[i * kLanes + l], qdd1[i] = qdd[i * kLanes + l];
          FixedLinkDynamics::EulerSinCos euler{};
          dynamics.InverseDynamics(q1.data(), qd1.data(), qdd1.data(), force1.data(), &euler);
          const bool done = l < evaluated;
          for (int i = 0; i < d; ++i)
            ASSERT_EQ(force[i * kLanes + l], done ? force1[i] : kUntouched)
                << set.name << ", " << n << " links, count " << count << ", lane " << l << ", force " << i;
          for (int i = 0; i < 3; ++i) {
            ASSERT_EQ(s[i * kLanes + l], done ? euler.sin[i] : kUntouched) << set.name << ", lane " << l;
            ASSERT_EQ(c[i * kLanes + l], done ? euler.cos[i] : kUntouched) << set.name << ", lane " << l;
          }
        }
      }
    }
    // The public entry point is the widest set's, and the Euler angles are optional.
    std::vector<double> force(d * kLanes), force_only(d * kLanes), s(3 * kLanes), c(3 * kLanes);
    dynamics.InverseDynamicsLanes(q.data(), qd.data(), qdd.data(), force.data(), s.data(), c.data(), kLanes, kLanes);
    dynamics.InverseDynamicsLanes(q.data(), qd.data(), qdd.data(), force_only.data(), nullptr, nullptr, kLanes, kLanes);
    EXPECT_EQ(force, force_only);
  }
}

// q'' from the terms the inverse dynamics kept (the controllers' sample and
// the plant's f(x) there share them) against the right-hand side's own lane
// kernel at the same states, in every instruction set, 1..6 links with a
// payload, 19 lanes (whole batches and a remainder), the first `count` only,
// with and without an external wrench: bit for bit, and no lane past count
// written. Both kernels come from fixed_link_terms-inl.h, so this guards
// against the split into blocks changing an operation, not the model (the
// tests above check the model).
TEST(FixedLinkDynamics, AccelerationFromKeptTermsIsBitIdenticalToTheLaneKernel) {
  std::mt19937_64 rng(37);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), value(-5.0, 5.0);
  constexpr int kLanes = 19;
  constexpr double kUntouched = 12345.0;
  for (int n = 1; n <= kMaxLinks; ++n) {
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    p.payload_kg = 0.2;
    const FixedLinkDynamics dynamics(p);
    const int d = 6 + n, m = 4 + n;
    std::vector<double> q(d * kLanes), qd(d * kLanes), sigma(d * kLanes), w(m * kLanes), external(6 * kLanes);
    for (auto& v : q) v = angle(rng);
    for (auto& v : qd) v = rate(rng);
    for (auto& v : sigma) v = value(rng);
    for (auto& v : w) v = value(rng);
    for (auto& v : external) v = value(rng);
    for (int l = 0; l < kLanes; ++l) w[l] += 30.0;
    const int points = static_cast<int>(dynamics.points().size());
    for (const lanes::InstructionSet& set : lanes::Available()) {
      for (int count : {1, 5, 8, 16, kLanes}) {
        for (const double* wrench : std::vector<const double*>{nullptr, external.data()}) {
          std::vector<double> kept(static_cast<size_t>(dynamics.KeptValuesPerLane()) * kLanes), force(d * kLanes);
          set.inverse_dynamics_lanes(p, dynamics.points().data(), points, q.data(), qd.data(), sigma.data(),
                                     force.data(), nullptr, nullptr, kLanes, count, kept.data());
          std::vector<double> from_kept(d * kLanes, kUntouched), direct(d * kLanes, kUntouched);
          set.acceleration_kept_lanes(p, kept.data(), w.data(), from_kept.data(), kLanes, count, wrench);
          set.kernel(p, dynamics.points().data(), points, q.data(), qd.data(), w.data(), direct.data(), kLanes, count,
                     wrench);
          for (int l = 0; l < kLanes; ++l)
            for (int i = 0; i < d; ++i)
              ASSERT_EQ(from_kept[i * kLanes + l], direct[i * kLanes + l])
                  << set.name << ", " << n << " links, count " << count << ", lane " << l << ", q''" << i
                  << (wrench ? ", external" : "");
          // Lanes past the batches that hold the first count stay as they were.
          const int evaluated = EvaluatedLanes(count, kLanes, set.width);
          for (int l = evaluated; l < kLanes; ++l)
            for (int i = 0; i < d; ++i) ASSERT_EQ(from_kept[i * kLanes + l], kUntouched) << set.name << ", lane " << l;
        }
      }
    }
    // The public entry points are the widest set's; the kept inverse
    // dynamics' forces are those of the plain one.
    std::vector<double> kept(static_cast<size_t>(dynamics.KeptValuesPerLane()) * kLanes), force(d * kLanes),
        plain(d * kLanes), from_kept(d * kLanes), direct(d * kLanes);
    dynamics.InverseDynamicsLanes(q.data(), qd.data(), sigma.data(), force.data(), nullptr, nullptr, kLanes, kLanes,
                                  kept.data());
    dynamics.InverseDynamicsLanes(q.data(), qd.data(), sigma.data(), plain.data(), nullptr, nullptr, kLanes, kLanes);
    EXPECT_EQ(force, plain);
    dynamics.AccelerationFromKept(kept.data(), w.data(), from_kept.data(), kLanes, kLanes, nullptr);
    dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), direct.data(), kLanes);
    EXPECT_EQ(from_kept, direct) << n << " links";
  }
}

// SameModel tells apart any change that changes the dynamics' bits.
TEST(FixedLinkDynamics, SameModelComparesEveryParameter) {
  const AerialManipulatorParameters base = AerialManipulatorParameters::Seed();
  const FixedLinkDynamics reference(base);
  EXPECT_TRUE(reference.SameModel(FixedLinkDynamics(base)));
  std::vector<AerialManipulatorParameters> changed(8, base);
  changed[0].body_mass_kg += 1e-12;
  changed[1].body_inertia_diag_kgm2[2] *= 1.01;
  changed[2].payload_kg = 0.05;
  changed[3].gravity_mps2 = 9.80665;
  changed[4].links[1].length_m *= 1.1;
  changed[5].links[2].mass_kg *= 0.9;
  changed[6].links[0].inertia_diag_kgm2[1] *= 1.1;
  changed[7].links.pop_back();
  for (size_t k = 0; k < changed.size(); ++k) {
    EXPECT_FALSE(reference.SameModel(FixedLinkDynamics(changed[k]))) << "change " << k;
    EXPECT_FALSE(FixedLinkDynamics(changed[k]).SameModel(reference)) << "change " << k;
  }
}

TEST(FixedLinkDynamics, TheScalarPathIsBitIdenticalInEveryInstructionSet) {
  // The scalar q'' and inverse dynamics run compiled for the widest set; the
  // baseline's build of the same code must give the same bits, with and
  // without an external wrench, and a non-finite state must stay non-finite
  // in the same places.
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), input(-5.0, 5.0);
  const std::vector<lanes::InstructionSet> sets = lanes::Available();
  const lanes::InstructionSet baseline = lanes::Baseline();
  // Every link count with and without a payload: forcing the terms' helpers
  // inline once changed the AVX-512 build's bits for 2 links with a payload.
  for (int variant = 0; variant < 2 * kMaxLinks; ++variant) {
    const int n = 1 + variant / 2;
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    p.links.back().length_m *= 1.3;
    p.payload_kg = variant % 2 ? 0.2 : 0.0;
    const FixedLinkDynamics dynamics(p);
    const ArmPoint* points = dynamics.points().data();
    const int num_points = static_cast<int>(dynamics.points().size());
    const int d = 6 + n, m = 4 + n;
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> q(d), qd(d), w(m), a(d), external(6);
      for (auto& v : q) v = angle(rng);
      for (auto& v : qd) v = rate(rng);
      for (auto& v : w) v = input(rng);
      for (auto& v : a) v = input(rng);
      for (auto& v : external) v = input(rng);
      w[0] += 30.0;
      if (trial == 7) q[4] = std::numeric_limits<double>::quiet_NaN();
      if (trial == 8) qd[6] = std::numeric_limits<double>::infinity();
      std::vector<double> ref(d), ref_ext(d), ref_force(d), got(d), got_ext(d), got_force(d);
      FixedLinkDynamics::EulerSinCos ref_euler{}, got_euler{};
      baseline.acceleration(p, points, num_points, q.data(), qd.data(), w.data(), ref.data(), nullptr);
      baseline.acceleration(p, points, num_points, q.data(), qd.data(), w.data(), ref_ext.data(), external.data());
      baseline.inverse_dynamics(p, points, num_points, q.data(), qd.data(), a.data(), ref_force.data(), &ref_euler);
      for (const lanes::InstructionSet& set : sets) {
        set.acceleration(p, points, num_points, q.data(), qd.data(), w.data(), got.data(), nullptr);
        set.acceleration(p, points, num_points, q.data(), qd.data(), w.data(), got_ext.data(), external.data());
        set.inverse_dynamics(p, points, num_points, q.data(), qd.data(), a.data(), got_force.data(), &got_euler);
        for (int i = 0; i < d; ++i) {
          // NaN != NaN: compare the bits' meaning, finite values with ==.
          const auto same = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)); };
          ASSERT_TRUE(same(got[i], ref[i])) << set.name << ", " << n << " links, trial " << trial << ", q''" << i;
          ASSERT_TRUE(same(got_ext[i], ref_ext[i])) << set.name << ", " << n << " links, trial " << trial;
          ASSERT_TRUE(same(got_force[i], ref_force[i])) << set.name << ", " << n << " links, trial " << trial;
        }
        for (int i = 0; i < 3; ++i) {
          ASSERT_TRUE(got_euler.sin[i] == ref_euler.sin[i] || std::isnan(ref_euler.sin[i])) << set.name;
          ASSERT_TRUE(got_euler.cos[i] == ref_euler.cos[i] || std::isnan(ref_euler.cos[i])) << set.name;
        }
      }
      // The public entry points are the widest set's.
      std::vector<double> public_qdd(d), public_force(d);
      dynamics.Acceleration(q.data(), qd.data(), w.data(), public_qdd.data());
      dynamics.InverseDynamics(q.data(), qd.data(), a.data(), public_force.data());
      for (int i = 0; i < d; ++i) {
        if (!std::isnan(ref[i])) {
          ASSERT_EQ(public_qdd[i], ref[i]);
        }
        if (!std::isnan(ref_force[i])) {
          ASSERT_EQ(public_force[i], ref_force[i]);
        }
      }
    }
  }
}

// An external generalised force: a world force F on the position coordinates
// and a body torque tau mapped to the Euler coordinates by Q^T, checked
// against the generic model's dense M, C q', G (q'' = M^-1 (B w - C q' - G +
// [F; Q^T tau; 0])), an independent path (its own Q and a (6 + n) solve).
TEST(FixedLinkDynamics, AnExternalForceAndTorqueEnterAsAGeneralisedForce) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), input(-5.0, 5.0), push(-2.0, 2.0);
  for (int n : {1, 3, 6}) {
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    p.payload_kg = 0.1;
    const AerialManipulator<double> generic(p);
    const FixedLinkDynamics fixed(p);
    for (int trial = 0; trial < 20; ++trial) {
      VectorQ<double> q(6 + n), qd(6 + n);
      VectorW<double> w(4 + n);
      for (int i = 0; i < 6 + n; ++i) q[i] = angle(rng), qd[i] = rate(rng);
      for (int i = 0; i < 4 + n; ++i) w[i] = input(rng);
      w[0] += 30.0;
      double external[6];
      for (double& e : external) e = push(rng);
      DynamicsTerms<double> terms;
      generic.ComputeTerms(q, qd, &terms);
      VectorQ<double> force = generic.InputMatrix(q) * w - terms.coriolis - terms.gravity;
      const Eigen::Vector3d f_world(external[0], external[1], external[2]);
      const Eigen::Vector3d tau_body(external[3], external[4], external[5]);
      force.head<3>() += f_world;
      force.segment<3>(3) += EulerRateToBodyRate(q[3], q[4]).transpose() * tau_body;
      const VectorQ<double> expected = terms.mass.ldlt().solve(force);
      VectorQ<double> got(6 + n), without(6 + n);
      fixed.Acceleration(q.data(), qd.data(), w.data(), got.data(), external);
      fixed.Acceleration(q.data(), qd.data(), w.data(), without.data());
      EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, expected.cwiseAbs().maxCoeff()))
          << n << " links";
      EXPECT_GT((got - without).cwiseAbs().maxCoeff(), 1e-3) << "the push must change q''";
    }
  }
}

// With no external force the null pointer path and a zero external force
// agree, and with one the lanes stay bit-identical to the scalar path in
// every instruction set (a scalar remainder too).
TEST(FixedLinkDynamics, LanesWithAnExternalForceAreBitIdenticalToTheScalarPath) {
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), input(-5.0, 5.0), push(-2.0, 2.0);
  constexpr int kLanes = 11;
  for (int n : {2, 3}) {
    AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
    p.links.resize(n);
    const FixedLinkDynamics dynamics(p);
    const int d = 6 + n, m = 4 + n;
    std::vector<double> q(d * kLanes), qd(d * kLanes), w(m * kLanes), ext(6 * kLanes), qdd(d * kLanes);
    for (auto& v : q) v = angle(rng);
    for (auto& v : qd) v = rate(rng);
    for (auto& v : w) v = input(rng);
    for (auto& v : ext) v = push(rng);
    for (int l = 0; l < kLanes; ++l) w[l] += 30.0;
    for (const lanes::InstructionSet& set : lanes::Available()) {
      set.kernel(p, dynamics.points().data(), static_cast<int>(dynamics.points().size()), q.data(), qd.data(),
                 w.data(), qdd.data(), kLanes, kLanes, ext.data());
      for (int l = 0; l < kLanes; ++l) {
        std::vector<double> q1(d), qd1(d), w1(m), e1(6), qdd1(d);
        for (int i = 0; i < d; ++i) q1[i] = q[i * kLanes + l], qd1[i] = qd[i * kLanes + l];
        for (int i = 0; i < m; ++i) w1[i] = w[i * kLanes + l];
        for (int i = 0; i < 6; ++i) e1[i] = ext[i * kLanes + l];
        dynamics.Acceleration(q1.data(), qd1.data(), w1.data(), qdd1.data(), e1.data());
        for (int i = 0; i < d; ++i)
          ASSERT_EQ(qdd[i * kLanes + l], qdd1[i]) << set.name << ", " << n << " links, lane " << l << ", q''" << i;
      }
    }
  }
}

TEST(FixedLinkDynamics, TheFirstLanesOnlyAreEvaluatedInWholeBatches) {
  const FixedLinkDynamics dynamics(AerialManipulatorParameters::Seed());
  constexpr int kLanes = 21, d = 9, m = 7;  // batches of 8, 4 or 2 and a remainder
  std::vector<double> q(d * kLanes), qd(d * kLanes), w(m * kLanes, 0.0), all(d * kLanes);
  for (int i = 0; i < d * kLanes; ++i) q[i] = 0.01 * (i % 17), qd[i] = 0.02 * (i % 11) - 0.1;
  for (int l = 0; l < kLanes; ++l) w[l] = 30.0 + 0.1 * l;
  dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), all.data(), kLanes);
  const int width = FixedLinkDynamics::LaneWidth();
  for (int count : {1, 3, width, width + 1, kLanes - 1, kLanes}) {
    constexpr double kUntouched = 12345.0;
    std::vector<double> first(d * kLanes, kUntouched);
    dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), first.data(), kLanes, count);
    const int evaluated = EvaluatedLanesOfEntryPoints(count, kLanes);
    for (int l = 0; l < kLanes; ++l)
      for (int i = 0; i < d; ++i)
        ASSERT_EQ(first[i * kLanes + l], l < evaluated ? all[i * kLanes + l] : kUntouched)
            << "count " << count << ", lane " << l << ", q''" << i;
  }
}

// Where AVX-512F runs, the lanes past its last whole batch that fit one AVX2
// batch go through AVX2 (cheaper for one batch): 17 of 21 lanes write 20,
// 9 write 12, 21 write all (5 past the batches: AVX-512F's lanes one by one).
TEST(FixedLinkDynamics, TheLastLanesTakeAnAvx2BatchBesideAvx512) {
  if (std::string(FixedLinkDynamics::LaneInstructionSet()) != "avx512f") GTEST_SKIP() << "no AVX-512F here";
  ASSERT_NE(lanes::Tail(), nullptr);
  EXPECT_STREQ(lanes::Tail()->name, "avx2");
  EXPECT_EQ(EvaluatedLanesOfEntryPoints(17, 21), 20);
  EXPECT_EQ(EvaluatedLanesOfEntryPoints(9, 21), 12);
  EXPECT_EQ(EvaluatedLanesOfEntryPoints(21, 21), 21);
  EXPECT_EQ(EvaluatedLanesOfEntryPoints(20, 22), 20);  // 16 + 4: the AVX2 batch ends at lane 20
  EXPECT_EQ(EvaluatedLanesOfEntryPoints(18, 19), 18);  // 16 + 4 would pass lane 19: AVX-512F's lanes one by one
}

// The entry points, whatever sets their lanes go through, give each lane the
// scalar path's bits for every count of 24 and of 21 lanes: q'', the inverse
// dynamics, and q'' from kept terms taken with a smaller count than they
// were kept with (so kept by one split of sets and taken by another).
TEST(FixedLinkDynamics, EveryCountOfTheEntryPointsIsBitIdenticalToTheScalarPath) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> angle(-1.2, 1.2), rate(-3.0, 3.0), value(-5.0, 5.0);
  AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  p.payload_kg = 0.2;
  const FixedLinkDynamics dynamics(p);
  const int d = 9, m = 7;
  for (int lanes : {24, 21}) {
    std::vector<double> q(d * lanes), qd(d * lanes), sigma(d * lanes), w(m * lanes);
    for (auto& v : q) v = angle(rng);
    for (auto& v : qd) v = rate(rng);
    for (auto& v : sigma) v = value(rng);
    for (auto& v : w) v = value(rng);
    for (int l = 0; l < lanes; ++l) w[l] += 30.0;
    // Each lane alone.
    std::vector<double> qdd1(d * lanes), force1(d * lanes);
    for (int l = 0; l < lanes; ++l) {
      double ql[9], qdl[9], sl[9], wl[7], a[9], f[9];
      for (int i = 0; i < d; ++i) ql[i] = q[i * lanes + l], qdl[i] = qd[i * lanes + l], sl[i] = sigma[i * lanes + l];
      for (int i = 0; i < m; ++i) wl[i] = w[i * lanes + l];
      dynamics.Acceleration(ql, qdl, wl, a);
      dynamics.InverseDynamics(ql, qdl, sl, f);
      for (int i = 0; i < d; ++i) qdd1[i * lanes + l] = a[i], force1[i * lanes + l] = f[i];
    }
    for (int count = 1; count <= lanes; ++count) {
      std::vector<double> qdd(d * lanes), force(d * lanes), kept(dynamics.KeptValuesPerLane() * lanes);
      dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), qdd.data(), lanes, count);
      dynamics.InverseDynamicsLanes(q.data(), qd.data(), sigma.data(), force.data(), nullptr, nullptr, lanes, count,
                                    kept.data());
      for (int l = 0; l < count; ++l)
        for (int i = 0; i < d; ++i) {
          ASSERT_EQ(qdd[i * lanes + l], qdd1[i * lanes + l]) << lanes << " lanes, count " << count << ", lane " << l;
          ASSERT_EQ(force[i * lanes + l], force1[i * lanes + l]) << lanes << " lanes, count " << count << ", lane " << l;
        }
      for (int taken : {1, (count + 1) / 2, count}) {
        std::vector<double> from_kept(d * lanes);
        dynamics.AccelerationFromKept(kept.data(), w.data(), from_kept.data(), lanes, taken, nullptr);
        for (int l = 0; l < taken; ++l)
          for (int i = 0; i < d; ++i)
            ASSERT_EQ(from_kept[i * lanes + l], qdd1[i * lanes + l])
                << lanes << " lanes, kept with " << count << ", taken with " << taken << ", lane " << l;
      }
    }
  }
}

TEST(FixedLinkDynamics, ANonFiniteLaneLeavesTheOthersUntouched) {
  const FixedLinkDynamics dynamics(AerialManipulatorParameters::Seed());
  constexpr int kLanes = 4, d = 9, m = 7;
  std::vector<double> q(d * kLanes, 0.3), qd(d * kLanes, 0.1), w(m * kLanes, 0.0), clean(d * kLanes), dirty(d * kLanes);
  for (int l = 0; l < kLanes; ++l) w[l] = 30.0;
  dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), clean.data(), kLanes);
  q[3 * kLanes + 1] = std::numeric_limits<double>::quiet_NaN();  // lane 1's roll
  qd[7 * kLanes + 2] = std::numeric_limits<double>::infinity();  // lane 2's joint-2 rate
  dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), dirty.data(), kLanes);
  for (int i = 0; i < d; ++i) {
    EXPECT_EQ(dirty[i * kLanes + 0], clean[i * kLanes + 0]) << i;
    EXPECT_EQ(dirty[i * kLanes + 3], clean[i * kLanes + 3]) << i;
  }
  bool lane1_flagged = false, lane2_flagged = false;
  for (int i = 0; i < d; ++i) {
    lane1_flagged = lane1_flagged || !std::isfinite(dirty[i * kLanes + 1]);
    lane2_flagged = lane2_flagged || !std::isfinite(dirty[i * kLanes + 2]);
  }
  EXPECT_TRUE(lane1_flagged);
  EXPECT_TRUE(lane2_flagged);
}

}  // namespace
}  // namespace sera::models
