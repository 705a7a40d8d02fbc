// Physics invariants of the aerial manipulator model.
#include "sera/models/aerial_manipulator.h"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sera/models/rotor_mixing.h"
#include "sera/solvers/cvode_integrator.h"
#include "sera/solvers/rk4_integrator.h"

namespace sera::models {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A physically consistent variant (slender links) so that tests do not depend
// on the seed's impossible link inertia; the seed's parameters are tested too.
AerialManipulatorParameters Consistent(int links, double payload = 0.0) {
  AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  p.body_inertia_diag_kgm2 = {0.03, 0.035, 0.06};
  p.links.assign(links, ArmLink{0.12, 0.08, {1e-5, 1.2e-4, 1.15e-4}});
  p.payload_kg = payload;
  return p;
}

VectorQ<double> RandomState(std::mt19937& rng, int dofs, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VectorQ<double> v(dofs);
  for (int i = 0; i < dofs; ++i) v[i] = scale * u(rng);
  return v;
}

// x = [q, qd] under a constant input w.
class FreeSystem : public solvers::OdeSystem {
 public:
  FreeSystem(const AerialManipulator<double>& model, VectorW<double> w) : model_(model), w_(w) {}
  int Dimension() const override { return 2 * model_.dofs(); }
  bool Derivative(double, const Eigen::VectorXd& x, Eigen::VectorXd& xd) override {
    const int n = model_.dofs();
    xd.head(n) = x.segment(n, n);
    xd.tail(n) = model_.Acceleration(x.head(n), x.segment(n, n), w_);
    return xd.allFinite();
  }

 private:
  const AerialManipulator<double>& model_;
  VectorW<double> w_;
};

double TotalEnergy(const AerialManipulator<double>& m, const Eigen::VectorXd& x) {
  const int n = m.dofs();
  return m.KineticEnergy(x.head(n), x.segment(n, n)) + m.PotentialEnergy(x.head(n));
}

TEST(AerialManipulator, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(7);
  for (int links : {1, 3, 6}) {
    for (bool seed_params : {true, false}) {
      AerialManipulatorParameters p = seed_params ? AerialManipulatorParameters::Seed() : Consistent(links, 0.2);
      if (seed_params) p.links.resize(links);
      AerialManipulator<double> model(p);
      for (int trial = 0; trial < 200; ++trial) {
        VectorQ<double> q = RandomState(rng, model.dofs(), 1.4);
        DynamicsTerms<double> terms;
        model.ComputeTerms(q, RandomState(rng, model.dofs(), 2.0), &terms);
        EXPECT_LT((terms.mass - terms.mass.transpose()).norm(), 1e-12 * terms.mass.norm());
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(terms.mass);
        EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "links " << links << " trial " << trial;
      }
    }
  }
}

TEST(AerialManipulator, QuadraticFormEqualsKineticEnergyBodyByBody) {
  std::mt19937 rng(11);
  for (int links : {1, 3, 5}) {
    AerialManipulator<double> model(Consistent(links, 0.15));
    for (int trial = 0; trial < 100; ++trial) {
      const VectorQ<double> q = RandomState(rng, model.dofs(), 1.3);
      const VectorQ<double> qd = RandomState(rng, model.dofs(), 3.0);
      DynamicsTerms<double> terms;
      model.ComputeTerms(q, qd, &terms);
      const double quadratic = 0.5 * qd.dot(terms.mass * qd);
      EXPECT_NEAR(quadratic, model.KineticEnergy(q, qd), 1e-12 * (1.0 + quadratic));
    }
  }
}

TEST(AerialManipulator, GravityIsTheGradientOfThePotential) {
  std::mt19937 rng(3);
  AerialManipulator<double> model(Consistent(3, 0.3));
  for (int trial = 0; trial < 50; ++trial) {
    const VectorQ<double> q = RandomState(rng, model.dofs(), 1.2);
    DynamicsTerms<double> terms;
    model.ComputeTerms(q, VectorQ<double>::Zero(model.dofs()), &terms);
    for (int i = 0; i < model.dofs(); ++i) {
      const double h = 1e-6;
      VectorQ<double> qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const double numeric = (model.PotentialEnergy(qp) - model.PotentialEnergy(qm)) / (2 * h);
      EXPECT_NEAR(terms.gravity[i], numeric, 1e-6) << "coordinate " << i;
    }
  }
}

TEST(AerialManipulator, ZeroGravityConservesEnergyAndMomentum) {
  AerialManipulatorParameters p = Consistent(3, 0.1);
  p.gravity_mps2 = 0.0;
  AerialManipulator<double> model(p);
  const int n = model.dofs();
  Eigen::VectorXd x(2 * n);
  x << 0.1, -0.2, 1.0, 0.2, -0.3, 0.4, -0.6, 0.8, 0.5,  //
      0.3, -0.1, 0.2, 1.5, -1.0, 2.0, 6.0, -8.0, 7.0;    // arm moving fast
  FreeSystem system(model, VectorW<double>::Zero(model.num_inputs()));
  solvers::Rk4Integrator rk4({.steps_per_interval = 500});
  const double e0 = TotalEnergy(model, x);
  const Eigen::Vector3d p0 = model.LinearMomentum(x.head(n), x.segment(n, n));
  double max_drift = 0.0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_EQ(rk4.Integrate(system, 0.05 * k, 0.05 * (k + 1), x), solvers::IntegrationStatus::kSuccess);
    max_drift = std::max(max_drift, std::abs(TotalEnergy(model, x) - e0) / e0);
  }
  EXPECT_LT(max_drift, 1e-9);
  const Eigen::Vector3d p1 = model.LinearMomentum(x.head(n), x.segment(n, n));
  EXPECT_LT((p1 - p0).norm(), 1e-9 * p0.norm());
}

TEST(AerialManipulator, CentreOfMassFallsAtGWithConstantHorizontalMomentum) {
  AerialManipulator<double> model(Consistent(3, 0.2));
  const int n = model.dofs();
  Eigen::VectorXd x(2 * n);
  x << 0.0, 0.0, 5.0, 0.1, 0.2, -0.3, -0.5, 0.6, 0.4,  //
      0.4, -0.3, 1.0, 1.0, 0.5, -0.7, 4.0, -3.0, 5.0;
  FreeSystem system(model, VectorW<double>::Zero(model.num_inputs()));
  solvers::CvodeIntegrator cvode({.method = solvers::CvodeMethod::kBdf,
                                  .relative_tolerance = 1e-11, .absolute_tolerance = 1e-12});
  const Eigen::Vector3d c0 = model.CentreOfMass(x.head(n));
  const Eigen::Vector3d momentum0 = model.LinearMomentum(x.head(n), x.segment(n, n));
  const double mass = model.parameters().total_mass_kg();
  const Eigen::Vector3d v0 = momentum0 / mass;
  const double t = 1.0;
  ASSERT_EQ(cvode.Integrate(system, 0.0, t, x), solvers::IntegrationStatus::kSuccess);
  const Eigen::Vector3d c1 = model.CentreOfMass(x.head(n));
  const Eigen::Vector3d expected = c0 + v0 * t - Eigen::Vector3d(0, 0, 0.5 * 9.81 * t * t);
  EXPECT_LT((c1 - expected).norm(), 1e-7);
  const Eigen::Vector3d momentum1 = model.LinearMomentum(x.head(n), x.segment(n, n));
  EXPECT_NEAR(momentum1[0], momentum0[0], 1e-8);
  EXPECT_NEAR(momentum1[1], momentum0[1], 1e-8);
  EXPECT_NEAR(momentum1[2], momentum0[2] - mass * 9.81 * t, 1e-7);
}

TEST(AerialManipulator, PowerBalanceMatchesGeneralizedInputForce) {
  AerialManipulator<double> model(Consistent(3, 0.1));
  const int n = model.dofs();
  Eigen::VectorXd x(2 * n);
  x << 0.2, 0.1, 2.0, 0.15, -0.1, 0.3, -0.4, 0.7, 0.2,  //
      0.5, -0.2, 0.3, 0.8, -0.6, 0.4, 2.0, -1.5, 1.0;
  VectorW<double> w(model.num_inputs());
  w << 25.0, 0.3, -0.2, 0.1, 0.05, -0.04, 0.03;
  FreeSystem system(model, w);
  solvers::Rk4Integrator rk4({.steps_per_interval = 200});
  const double h = 1e-3;
  Eigen::VectorXd forward = x, backward = x;
  ASSERT_EQ(rk4.Integrate(system, 0.0, h, forward), solvers::IntegrationStatus::kSuccess);
  FreeSystem reverse(model, w);
  // Integrate backwards in time by flipping the sign of the derivative.
  struct Reversed : solvers::OdeSystem {
    FreeSystem& inner;
    explicit Reversed(FreeSystem& s) : inner(s) {}
    int Dimension() const override { return inner.Dimension(); }
    bool Derivative(double t, const Eigen::VectorXd& y, Eigen::VectorXd& yd) override {
      const bool ok = inner.Derivative(-t, y, yd);
      yd = -yd;
      return ok;
    }
  } reversed(reverse);
  ASSERT_EQ(rk4.Integrate(reversed, 0.0, h, backward), solvers::IntegrationStatus::kSuccess);
  const double power_numeric = (TotalEnergy(model, forward) - TotalEnergy(model, backward)) / (2 * h);
  const VectorQ<double> qd = x.segment(n, n);
  const double power = qd.dot(model.InputMatrix(x.head(n)) * w);
  EXPECT_NEAR(power_numeric, power, 1e-5 * (1.0 + std::abs(power)));
}

TEST(AerialManipulator, HoverInputHoldsTheSystemStill) {
  for (const auto& p : {AerialManipulatorParameters::Seed(), Consistent(4, 0.3)}) {
    AerialManipulator<double> model(p);
    VectorQ<double> q = VectorQ<double>::Zero(model.dofs());
    q[2] = 1.0;
    q[5] = 0.7;
    for (int i = 0; i < model.num_links(); ++i) q[6 + i] = (i % 2 ? 0.6 : -0.4);
    const VectorW<double> w = model.HoverInput(q);
    const VectorQ<double> qdd = model.Acceleration(q, VectorQ<double>::Zero(model.dofs()), w);
    EXPECT_LT(qdd.norm(), 1e-10);
    EXPECT_GT(w[0], p.total_mass_kg() * 9.81 * 0.99);
  }
}

TEST(AerialManipulator, EndEffectorMatchesTheSeedConfigurationB) {
  AerialManipulator<double> model(AerialManipulatorParameters::Seed());
  VectorQ<double> q = VectorQ<double>::Zero(9);
  q[6] = 0.0;
  q[7] = 45 * kDeg;
  q[8] = 45 * kDeg;
  const Eigen::Vector3d body = model.EndEffectorPosition(q);
  EXPECT_NEAR(body[0], 0.1 + 0.1 * std::cos(45 * kDeg), 1e-12);
  EXPECT_NEAR(body[0], 0.1707, 1e-4);
  EXPECT_NEAR(body[1], 0.0, 1e-12);
  EXPECT_NEAR(body[2], -0.1707, 1e-4);
  q[2] = 0.3;
  EXPECT_NEAR(model.EndEffectorPosition(q)[2], 0.1293, 1e-4);
  // Yawing the body turns the arm with it.
  q[5] = std::numbers::pi / 2;
  EXPECT_NEAR(model.EndEffectorPosition(q)[1], 0.1707, 1e-4);
}

TEST(AerialManipulator, EndEffectorVelocityIsTheTimeDerivativeOfItsPosition) {
  std::mt19937 rng(5);
  AerialManipulator<double> model(Consistent(3));
  const VectorQ<double> q = RandomState(rng, 9, 1.0), qd = RandomState(rng, 9, 2.0);
  const double h = 1e-6;
  const Eigen::Vector3d numeric =
      (model.EndEffectorPosition(q + h * qd) - model.EndEffectorPosition(q - h * qd)) / (2 * h);
  EXPECT_LT((numeric - model.EndEffectorVelocity(q, qd)).norm(), 1e-7);
}

TEST(AerialManipulatorParameters, InvalidFieldsAreNamed) {
  AerialManipulatorParameters p = AerialManipulatorParameters::Seed();
  p.links[1].mass_kg = -0.1;
  try {
    p.Validate();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plant.links[1].mass_kg"), std::string::npos);
  }
  p = AerialManipulatorParameters::Seed();
  p.links.assign(7, ArmLink{});
  EXPECT_THROW(p.Validate(), std::invalid_argument);
  p = AerialManipulatorParameters::Seed();
  p.body_inertia_diag_kgm2[2] = 0.0;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(AerialManipulatorParameters, SeedLinkInertiaBreaksTheTriangleInequality) {
  const auto warnings = AerialManipulatorParameters::Seed().InertiaWarnings();
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_NE(warnings[0].find("plant.links[0]"), std::string::npos);
  EXPECT_TRUE(Consistent(3).InertiaWarnings().empty());
}

TEST(RotorMixing, ForcesReproduceTheWrenchAndClipStaysInBounds) {
  RotorMixing mixing(0.1, 7.5e-7 / 3.13e-5);
  const Eigen::Vector4d wrench(22.0, 0.5, -0.3, 0.01);
  const Eigen::Vector4d f = mixing.RotorForces(wrench);
  EXPECT_LT((mixing.Wrench(f) - wrench).norm(), 1e-12);
  EXPECT_NEAR(f.sum(), 22.0, 1e-12);
  const Eigen::Vector4d clipped = RotorMixing::Clip(Eigen::Vector4d(-1, 3, 30, 5), 0.0, 10.0);
  EXPECT_EQ(clipped, Eigen::Vector4d(0, 3, 10, 5));
}

}  // namespace
}  // namespace sera::models

namespace sera::models {
namespace {

TEST(AerialManipulator, GeneralizedInputForceEqualsInputMatrixTimesW) {
  std::mt19937 rng(13);
  AerialManipulator<double> model(AerialManipulatorParameters::Seed());
  for (int trial = 0; trial < 20; ++trial) {
    const VectorQ<double> q = RandomState(rng, 9, 1.2);
    VectorW<double> w(7);
    for (int i = 0; i < 7; ++i) w[i] = std::uniform_real_distribution<double>(-5, 5)(rng);
    EXPECT_LT((model.GeneralizedInputForce(q, w) - model.InputMatrix(q) * w).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace sera::models
