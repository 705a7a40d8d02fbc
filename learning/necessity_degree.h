#pragma once
// The monitor of the self-reflective strategy (seed §2.3.1): the necessity
// degree α of eq. (2.1), the new-situation decision, and the maximum number
// of learning episodes of eq. (2.6).
//
// Plain numbers in and out: a SituationReading is what one execution of the
// current policy in the (possibly) new situation measured; any task that can
// say how far it tilted, how far its centre moved and how far its end
// effector travelled can use it.
//
//   learning::NecessityDegreeParameters p;            // Table 2.2 defaults
//   learning::SituationReading r{0.0, 0.0, 0.029, 0.1848};
//   double alpha = learning::NecessityDegree(r, p);    // 0.060
//   bool is_new = learning::IsNewSituation(alpha, p.alpha_threshold);
//   long long cap = learning::MaxEpisodes(alpha, 10000, 2.0, p.alpha_threshold);

#include <array>
#include <string>
#include <string_view>

namespace sera::learning {

// How each criterion of (2.1) is "normalized first" (L139; the seed does not
// say how, ambiguity A1 of the notes).
enum class NecessityNormalisation {
  // (x - x_e) / x_e for roll, pitch and CoG change, ΔE_e/ΔE as it stands.
  // Its floor for a complete, undisturbed A→B move (ΔE = 0.1848 m) is
  // σ(-3 + 0.0541) = 0.0499, the seed's smallest reported α (0.05, L324).
  kRelative,
  // x - x_e in SI units (rad, m) as written in (2.1), ΔE_e/ΔE as it stands:
  // the floor is then σ(-1.047 - 1.047 - 0.15 + 0.054) = 0.10.
  kRawSi,
};
// "relative", "raw".
std::string_view NecessityNormalisationName(NecessityNormalisation n);
// Throws std::invalid_argument naming `field` unless `name` is one of the
// names above.
NecessityNormalisation ParseNecessityNormalisation(std::string_view name,
                                                   std::string_view field);

// The parameters of (2.1) and of the decision; defaults are Table 2.2's.
struct NecessityDegreeParameters {
  std::array<double, 4> a = {1.0, 1.0, 1.0, 1.0};  // importance weights a1..a4, >= 0
  double phi_e_rad = 60.0 * 3.14159265358979323846 / 180.0;    // critical roll φ_e, > 0
  double theta_e_rad = 60.0 * 3.14159265358979323846 / 180.0;  // critical pitch θ_e, > 0
  double cog_change_e_m = 0.15;        // critical CoG change ΔC_Qe (m), > 0
  double end_effector_change_e_m = 0.01;  // least effective end-effector move ΔE_e (m), > 0
  double alpha_threshold = 0.5;        // α_th, [0, 1]
  NecessityNormalisation normalisation = NecessityNormalisation::kRelative;

  // False with "alpha_threshold: expected [0, 1], got 2" style reasons.
  bool IsValid(std::string* why) const;
};

// What one execution of the current policy measured (A2-A4 of the notes:
// extremes over the execution, signs dropped).
struct SituationReading {
  double max_abs_roll_rad = 0.0;      // max_t |φ(t)|
  double max_abs_pitch_rad = 0.0;     // max_t |θ(t)|
  double cog_change_m = 0.0;          // ΔC_Q >= 0
  double end_effector_change_m = 0.0;  // ΔE >= 0; 0 gives α = 1 (L258)
};

// The logistic function 1 / (1 + e^-x).
double Sigmoid(double x);

// The argument of the sigmoid in (2.1): the weighted sum of the normalised
// criteria; +infinity when ΔE = 0. Throws std::invalid_argument for invalid
// parameters or a reading with a negative or non-finite field.
double NecessityArgument(const SituationReading& reading, const NecessityDegreeParameters& p);

// α of eq. (2.1) in [0, 1]; exactly 1 when ΔE = 0 (the end effector did not
// move at all, L258). Throws as NecessityArgument.
double NecessityDegree(const SituationReading& reading, const NecessityDegreeParameters& p);

// The new-situation decision: new ⟺ α > α_th (L135). The same predicate
// picks the branch of (2.6) (which writes α ≥ α_th; the two differ only at
// equality, A6).
inline bool IsNewSituation(double alpha, double alpha_threshold) {
  return alpha > alpha_threshold;
}

// Eq. (2.6): episode_max_init (1 + b α) when the situation is new, else
// episode_max_init ("just in case", L177), rounded to the nearest integer.
// Throws std::invalid_argument unless episode_max_init >= 1, b >= 0 (finite),
// α and α_th in [0, 1].
long long MaxEpisodes(double alpha, long long episode_max_init, double b, double alpha_threshold);

}  // namespace sera::learning
