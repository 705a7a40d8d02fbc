#include "sera/models/aerial_manipulator_parameters.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sera::models {
namespace {

void RequirePositive(double value, const std::string& field) {
  if (!(std::isfinite(value) && value > 0.0)) {
    std::ostringstream os;
    os << field << ": expected a finite value > 0, got " << value;
    throw std::invalid_argument(os.str());
  }
}

void RequireNonNegative(double value, const std::string& field) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    std::ostringstream os;
    os << field << ": expected a finite value >= 0, got " << value;
    throw std::invalid_argument(os.str());
  }
}

void RequirePositiveInertia(const Eigen::Vector3d& inertia, const std::string& field) {
  for (int a = 0; a < 3; ++a) RequirePositive(inertia[a], field + "[" + std::to_string(a) + "]");
}

}  // namespace

bool SatisfiesTriangleInequality(const Eigen::Vector3d& d) {
  // A small relative slack so that a thin rod (I_x -> 0, I_y = I_z) passes.
  const double slack = 1e-12 * d.sum();
  return d[0] + d[1] >= d[2] - slack && d[1] + d[2] >= d[0] - slack &&
         d[0] + d[2] >= d[1] - slack;
}

double AerialManipulatorParameters::total_mass_kg() const {
  double m = body_mass_kg + payload_kg;
  for (const auto& link : links) m += link.mass_kg;
  return m;
}

void AerialManipulatorParameters::Validate() const {
  RequirePositive(body_mass_kg, "plant.body.mass_kg");
  RequirePositiveInertia(body_inertia_diag_kgm2, "plant.body.inertia_diag_kgm2");
  RequirePositive(rotor_arm_length_m, "plant.body.rotor_arm_length_m");
  RequirePositive(thrust_factor, "plant.body.thrust_factor");
  RequirePositive(drag_factor, "plant.body.drag_factor");
  if (links.empty() || num_links() > kMaxLinks) {
    throw std::invalid_argument("plant.links: expected 1 to " + std::to_string(kMaxLinks) +
                                " links, got " + std::to_string(links.size()));
  }
  for (int i = 0; i < num_links(); ++i) {
    const std::string prefix = "plant.links[" + std::to_string(i) + "]";
    RequirePositive(links[i].length_m, prefix + ".length_m");
    RequirePositive(links[i].mass_kg, prefix + ".mass_kg");
    RequirePositiveInertia(links[i].inertia_diag_kgm2, prefix + ".inertia_diag_kgm2");
  }
  RequireNonNegative(payload_kg, "plant.payload_kg");
  RequireNonNegative(gravity_mps2, "plant.gravity_mps2");
}

std::vector<std::string> AerialManipulatorParameters::InertiaWarnings() const {
  std::vector<std::string> warnings;
  auto check = [&](const Eigen::Vector3d& d, const std::string& body) {
    if (SatisfiesTriangleInequality(d)) return;
    std::ostringstream os;
    os << body << " inertia diag(" << d[0] << ", " << d[1] << ", " << d[2]
       << ") kg m^2 breaks the triangle inequality I_a + I_b >= I_c: no rigid body has it";
    warnings.push_back(os.str());
  };
  check(body_inertia_diag_kgm2, "plant.body");
  for (int i = 0; i < num_links(); ++i) {
    check(links[i].inertia_diag_kgm2, "plant.links[" + std::to_string(i) + "]");
  }
  return warnings;
}

}  // namespace sera::models
