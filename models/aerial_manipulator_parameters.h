#pragma once
// Physical parameters of the quadrotor-with-arm system of the seed's §5.3.
//
// AerialManipulatorParameters holds everything a model of the quadrotor body,
// its rotors and a planar arm of 1–6 links needs. `Seed()` returns Table 5.1.
// Validate() throws std::invalid_argument naming the first bad field;
// InertiaWarnings() lists bodies whose diagonal inertia breaks the triangle
// inequality of rigid bodies (Table 5.1's own links do).
//
//   auto params = AerialManipulatorParameters::Seed();
//   params.links[0].length_m = 0.05;
//   params.Validate();
//   AerialManipulator<double> plant(params);

#include <string>
#include <vector>

#include <Eigen/Core>

namespace sera::models {

inline constexpr int kMaxLinks = 6;
inline constexpr int kBaseDofs = 6;  // x y z phi theta psi
inline constexpr int kMaxDofs = kBaseDofs + kMaxLinks;

/// One link of the planar arm; its own x axis lies along the link and its
/// y axis is the joint axis.
struct ArmLink {
  double length_m = 0.1;                                      ///< L_i (m)
  double mass_kg = 0.1;                                       ///< m_i (kg)
  Eigen::Vector3d inertia_diag_kgm2{0.0025, 0.0025, 0.0075};  ///< about its CoG (kg m^2)

  bool operator==(const ArmLink&) const = default;
};

struct AerialManipulatorParameters {
  double body_mass_kg = 2.0;                                  ///< m_b (kg)
  Eigen::Vector3d body_inertia_diag_kgm2{1.24, 1.24, 2.48};   ///< I_b (kg m^2)
  double rotor_arm_length_m = 0.1;                            ///< l (m)
  double thrust_factor = 3.13e-5;                             ///< gamma_t
  double drag_factor = 7.5e-7;                                ///< gamma_d
  std::vector<ArmLink> links{ArmLink{}, ArmLink{}, ArmLink{}};
  double payload_kg = 0.0;  ///< point mass at the end effector (kg)
  double gravity_mps2 = 9.81;

  /// Table 5.1 of the seed, no payload.
  static AerialManipulatorParameters Seed() { return {}; }

  int num_links() const { return static_cast<int>(links.size()); }
  int dofs() const { return kBaseDofs + num_links(); }
  int num_inputs() const { return 4 + num_links(); }  ///< f_z, mu (3), tau (n)
  double total_mass_kg() const;
  /// c = gamma_d / gamma_t of (5.18) (m).
  double drag_thrust_ratio() const { return drag_factor / thrust_factor; }

  /// Every field equal (a new field takes part by itself).
  bool operator==(const AerialManipulatorParameters&) const = default;

  /// Throws std::invalid_argument naming the first field outside its range.
  void Validate() const;
  /// One message per body whose inertia diagonal breaks I_a + I_b >= I_c.
  std::vector<std::string> InertiaWarnings() const;
};

/// True when a diagonal inertia could belong to a real rigid body.
bool SatisfiesTriangleInequality(const Eigen::Vector3d& inertia_diag);

}  // namespace sera::models
