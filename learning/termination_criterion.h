#pragma once
// Self-evaluation of the self-reflective strategy (seed §2.3.3): the
// termination criterion TC of eq. (2.7) and the outcome classes that
// TC_th <= TC_th_max defines (L187-L189, L288).
//
//   learning::TerminationParameters p;         // Table 2.2 defaults
//   learning::TaskOutcome out;                  // from one greedy execution
//   out.end_effector_m = {0.17, 0.0, 0.13};
//   out.position_m = {0.0, 0.0, 0.3};
//   out.settling_time_s = 4.0;
//   double tc = learning::TerminationCriterion(out, p);   // 0: on target, settled early
//   learning::ReflectionStatus s = learning::ClassifyTermination(tc, p);

#include <array>
#include <string>
#include <string_view>

namespace sera::learning {

// The time term of (2.7) (units and sign are not given, A16 of the notes).
enum class TimePenaltyForm {
  kOneSided,   // c2 max(0, t_s - t_sr)^2: settling early is not punished (default)
  kSymmetric,  // c2 (t_s - t_sr)^2, as printed
  kRelative,   // c2 ((t_s - t_sr) / t_sr)^2
};
// "one-sided", "symmetric", "relative".
std::string_view TimePenaltyFormName(TimePenaltyForm form);
// Throws std::invalid_argument naming `field` for any other name.
TimePenaltyForm ParseTimePenaltyForm(std::string_view name, std::string_view field);

// The parameters of (2.7) and the stop rule; defaults are Table 2.2's, in SI
// units with angles in radians.
struct TerminationParameters {
  double c1 = 80.0;  // accuracy weight, >= 0
  double c2 = 20.0;  // stabilisation-time weight, >= 0
  double tc_threshold = 0.7;       // TC_th: stop once TC <= TC_th, >= 0
  double tc_threshold_max = 0.95;  // TC_th_max: the loosest TC that is still stable, >= TC_th
  std::array<double, 3> position_ref_m = {0.0, 0.0, 0.3};             // p_r
  std::array<double, 3> attitude_ref_rad = {0.0, 0.0, 0.0};           // Ω_r
  std::array<double, 3> end_effector_ref_m = {0.17, 0.0, 0.13};       // p_er
  double settling_time_ref_s = 10.0;                                  // t_sr, >= 0 (> 0 for kRelative)
  TimePenaltyForm time_form = TimePenaltyForm::kOneSided;

  // False with "tc_threshold: expected <= tc_threshold_max (0.95), got 1" style reasons.
  bool IsValid(std::string* why) const;
};

// The state a greedy execution of the current policy ends in (errors taken at
// the end of the execution, A16), and how it went.
struct TaskOutcome {
  std::array<double, 3> end_effector_m = {0.0, 0.0, 0.0};  // p_e (world frame)
  std::array<double, 3> position_m = {0.0, 0.0, 0.0};      // p
  std::array<double, 3> attitude_rad = {0.0, 0.0, 0.0};    // Ω = (φ, θ, ψ)
  double settling_time_s = 0.0;  // t_s (s), e.g. learning::SettlingMeter::GradedTime (A17)
  bool settled = false;
  bool crashed = false;       // the execution failed physically (a crash ends the task)
  double performance = 0.0;   // the task's own score, higher is better (reports only)
};

// TC of eq. (2.7):
//   c1 (|p_e - p_er|^2 + |p - p_r|^2 + |Ω - Ω_r|^2) + c2 time_term(t_s, t_sr).
// A crashed execution has TC = +infinity: it is never finished and always
// unstable. Throws std::invalid_argument for invalid parameters or a
// non-finite outcome field.
double TerminationCriterion(const TaskOutcome& outcome, const TerminationParameters& p);

// How a reflection (or a situation that is not new) ended.
enum class ReflectionStatus {
  kNotNew,       // α <= α_th: the current policy is kept, TC := 0 (L187)
  kFinished,     // TC <= TC_th
  kStable,       // TC_th < TC <= TC_th_max: no crash, the task not done with the expected accuracy and time
  kUnstable,     // TC > TC_th_max
};
// "not-new", "finished", "stable-not-finished", "unstable".
std::string_view ReflectionStatusName(ReflectionStatus status);

// The class of a reflection that ended with criterion `tc`.
ReflectionStatus ClassifyTermination(double tc, const TerminationParameters& p);

}  // namespace sera::learning
