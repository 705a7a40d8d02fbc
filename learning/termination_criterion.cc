#include "sera/learning/termination_criterion.h"

#include "sera/models/field_error.h"
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sera::learning {
namespace {

using models::FailWith;
using models::FieldGot;

double SquaredDistance(const std::array<double, 3>& x, const std::array<double, 3>& y) {
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) sum += (x[i] - y[i]) * (x[i] - y[i]);
  return sum;
}

bool AllFinite(const std::array<double, 3>& x) {
  return std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]);
}

}  // namespace

std::string_view TimePenaltyFormName(TimePenaltyForm form) {
  switch (form) {
    case TimePenaltyForm::kOneSided:
      return "one-sided";
    case TimePenaltyForm::kSymmetric:
      return "symmetric";
    case TimePenaltyForm::kRelative:
      return "relative";
  }
  return "?";
}

TimePenaltyForm ParseTimePenaltyForm(std::string_view name, std::string_view field) {
  if (name == "one-sided") return TimePenaltyForm::kOneSided;
  if (name == "symmetric") return TimePenaltyForm::kSymmetric;
  if (name == "relative") return TimePenaltyForm::kRelative;
  throw std::invalid_argument(std::string(field) +
                              ": expected one-sided, symmetric or relative, got '" +
                              std::string(name) + "'");
}

bool TerminationParameters::IsValid(std::string* why) const {
  if (!std::isfinite(c1) || c1 < 0.0) return FailWith(why, FieldGot("c1", "a finite value >= 0", c1));
  if (!std::isfinite(c2) || c2 < 0.0) return FailWith(why, FieldGot("c2", "a finite value >= 0", c2));
  if (!std::isfinite(tc_threshold) || tc_threshold < 0.0) {
    return FailWith(why, FieldGot("tc_threshold", "a finite value >= 0", tc_threshold));
  }
  if (!std::isfinite(tc_threshold_max)) {
    return FailWith(why, FieldGot("tc_threshold_max", "a finite value", tc_threshold_max));
  }
  if (tc_threshold > tc_threshold_max) {
    std::ostringstream max;
    max << "<= tc_threshold_max (" << tc_threshold_max << ")";
    return FailWith(why, FieldGot("tc_threshold", max.str(), tc_threshold));
  }
  if (!AllFinite(position_ref_m)) return FailWith(why, "position_ref: expected finite values");
  if (!AllFinite(attitude_ref_rad)) return FailWith(why, "attitude_ref: expected finite values");
  if (!AllFinite(end_effector_ref_m)) return FailWith(why, "end_effector_ref: expected finite values");
  const bool relative = time_form == TimePenaltyForm::kRelative;
  if (!std::isfinite(settling_time_ref_s) || settling_time_ref_s < 0.0 ||
      (relative && settling_time_ref_s == 0.0)) {
    return FailWith(why, FieldGot("settling_time_ref", relative ? "> 0 (s) for the relative form" : ">= 0 (s)",
                         settling_time_ref_s));
  }
  return true;
}

double TerminationCriterion(const TaskOutcome& outcome, const TerminationParameters& p) {
  std::string why;
  if (!p.IsValid(&why)) throw std::invalid_argument(why);
  if (outcome.crashed) return std::numeric_limits<double>::infinity();
  if (!AllFinite(outcome.end_effector_m) || !AllFinite(outcome.position_m) ||
      !AllFinite(outcome.attitude_rad) || !std::isfinite(outcome.settling_time_s)) {
    throw std::invalid_argument("outcome: expected finite positions, attitude and settling time");
  }
  const double accuracy = SquaredDistance(outcome.end_effector_m, p.end_effector_ref_m) +
                          SquaredDistance(outcome.position_m, p.position_ref_m) +
                          SquaredDistance(outcome.attitude_rad, p.attitude_ref_rad);
  const double late = outcome.settling_time_s - p.settling_time_ref_s;
  double time = 0.0;
  switch (p.time_form) {
    case TimePenaltyForm::kOneSided:
      time = late > 0.0 ? late * late : 0.0;
      break;
    case TimePenaltyForm::kSymmetric:
      time = late * late;
      break;
    case TimePenaltyForm::kRelative:
      time = (late / p.settling_time_ref_s) * (late / p.settling_time_ref_s);
      break;
  }
  return p.c1 * accuracy + p.c2 * time;
}

std::string_view ReflectionStatusName(ReflectionStatus status) {
  switch (status) {
    case ReflectionStatus::kNotNew:
      return "not-new";
    case ReflectionStatus::kFinished:
      return "finished";
    case ReflectionStatus::kStable:
      return "stable-not-finished";
    case ReflectionStatus::kUnstable:
      return "unstable";
  }
  return "?";
}

ReflectionStatus ClassifyTermination(double tc, const TerminationParameters& p) {
  if (tc <= p.tc_threshold) return ReflectionStatus::kFinished;
  if (tc <= p.tc_threshold_max) return ReflectionStatus::kStable;
  return ReflectionStatus::kUnstable;
}

}  // namespace sera::learning
