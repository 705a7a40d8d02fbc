#include "sera/solvers/embedded_rk_lanes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace sera::solvers {

EmbeddedRkLanes::EmbeddedRkLanes(const EmbeddedRkOptions& options, int lanes, int dimension)
    : options_(options), lanes_(lanes), n_(dimension) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (options_.fixed_steps_per_interval != 0)
    throw std::invalid_argument("embedded rk lanes: adaptive steps only (fixed_steps_per_interval 0)");
  if (lanes < 1) throw std::invalid_argument("embedded rk lanes: expected >= 1 lanes, got " + std::to_string(lanes));
  if (dimension < 1) throw std::invalid_argument("embedded rk lanes: expected dimension >= 1");
  tableau_ = &EmbeddedRkIntegrator::TableauOf(options_.method);
  name_ = EmbeddedRkIntegrator(options_).Name();
  exponent_ = -1.0 / (tableau_->embedded_order + 1);
  for (auto* v : {&t_, &h_, &h_step_, &h_next_, &error_, &stage_time_}) v->assign(lanes, 0.0);
  coefficient_.assign(7 * static_cast<size_t>(lanes), 0.0);
  for (auto* v : {&running_, &to_end_, &rejected_last_, &ok_}) v->assign(lanes, 0);
  steps_.assign(lanes, 0);
  evaluations_.assign(lanes, 0);
  last_error_.assign(lanes, std::string());
  for (int s = 0; s < tableau_->stages; ++s) k_[s].assign(static_cast<size_t>(n_) * lanes, 0.0);
  stage_.assign(static_cast<size_t>(n_) * lanes, 0.0);
}

void EmbeddedRkLanes::Reset(int lane) { h_next_.at(lane) = 0.0; }

void EmbeddedRkLanes::Fail(int l, IntegrationStatus why, IntegrationStatus* status) {
  status[l] = why;
  running_[l] = 0;
}

namespace {

// The lanes' arithmetic loops, compiled for AVX-512F and AVX2 beside the
// baseline and picked at load time (GCC function multi-versioning). The
// same IEEE operations in the same order on every path (no FMA contraction
// in this file), so the choice changes speed only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SERA_LANE_LOOP __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SERA_LANE_LOOP
#endif

// stage = x + c_0 k_0 + c_1 k_1 + ..., terms added one after another per
// value, c_j per lane (L values each). Eight lanes at a time are kept in a
// vector register across the terms (GCC vector extension: one zmm with
// AVX-512, split into narrower registers elsewhere).
typedef double Lanes8 __attribute__((vector_size(64)));
typedef long long Bits8 __attribute__((vector_size(64)));

SERA_LANE_LOOP void StageValues(int n, int L, const double* x, int terms, const double* const* k,
                                const double* coefficient, double* stage) {
  const int L8 = L - L % 8;
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < L8; l += 8) {
      Lanes8 v, c, kj;
      std::memcpy(&v, x + i * L + l, sizeof v);
      for (int j = 0; j < terms; ++j) {
        std::memcpy(&c, coefficient + j * L + l, sizeof c);
        std::memcpy(&kj, k[j] + i * L + l, sizeof kj);
        v += c * kj;
      }
      std::memcpy(stage + i * L + l, &v, sizeof v);
    }
    for (int l = L8; l < L; ++l) {
      double v = x[i * L + l];
      for (int j = 0; j < terms; ++j) v += coefficient[j * L + l] * k[j][i * L + l];
      stage[i * L + l] = v;
    }
  }
}

// sum_i (h e_i / (atol + rtol max(|x_i|, |x_new_i|)))^2 per lane, e_i =
// sum_j e_j k_j,i, in i order.
SERA_LANE_LOOP void SquaredErrors(int n, int L, int stages, const double* e, const double* const* k, const double* x,
                                  const double* x_new, const double* h, double atol, double rtol, double* sum) {
  for (int l = 0; l < L; ++l) sum[l] = 0.0;
  const int L8 = L - L % 8;
  const Bits8 magnitude = {~(1LL << 63), ~(1LL << 63), ~(1LL << 63), ~(1LL << 63),
                           ~(1LL << 63), ~(1LL << 63), ~(1LL << 63), ~(1LL << 63)};
  for (int i = 0; i < n; ++i) {
    for (int l = 0; l < L8; l += 8) {
      Lanes8 ei = {}, kj, xi, xn, hl, acc;
      for (int j = 0; j < stages; ++j) {
        std::memcpy(&kj, k[j] + i * L + l, sizeof kj);
        ei += e[j] * kj;
      }
      std::memcpy(&xi, x + i * L + l, sizeof xi);
      std::memcpy(&xn, x_new + i * L + l, sizeof xn);
      std::memcpy(&hl, h + l, sizeof hl);
      // |v| clears the sign bit, as std::abs; max(a, b) is (a < b) ? b : a, as std::max.
      const Lanes8 ax = (Lanes8)((Bits8)xi & magnitude), an = (Lanes8)((Bits8)xn & magnitude);
      const Lanes8 scale = atol + rtol * (ax < an ? an : ax);
      const Lanes8 r = hl * ei / scale;
      std::memcpy(&acc, sum + l, sizeof acc);
      acc += r * r;
      std::memcpy(sum + l, &acc, sizeof acc);
    }
    for (int l = L8; l < L; ++l) {
      double ei = 0.0;
      for (int j = 0; j < stages; ++j) ei += e[j] * k[j][i * L + l];
      const double scale = atol + rtol * std::max(std::abs(x[i * L + l]), std::abs(x_new[i * L + l]));
      const double r = h[l] * ei / scale;
      sum[l] += r * r;
    }
  }
}

}  // namespace

// stage = x + sum_j (h a_sj) k_j in EmbeddedRkIntegrator::TrialStep's order,
// then k_s = f(stage) for every lane; lanes whose f fails stop.
void EmbeddedRkLanes::EvaluateStage(LaneOdeSystem& system, const double* x, int s, IntegrationStatus* status) {
  const auto& tab = *tableau_;
  const int L = lanes_;
  int terms = 0;  // the stage's nonzero terms
  const double* k[7];
  double* coefficient = coefficient_.data();
  for (int j = 0; j < s; ++j) {
    if (tab.a[s][j] == 0.0) continue;
    for (int l = 0; l < L; ++l) coefficient[terms * L + l] = h_step_[l] * tab.a[s][j];
    k[terms++] = k_[j].data();
  }
  StageValues(n_, L, x, terms, k, coefficient, stage_.data());
  for (int l = 0; l < L; ++l) {
    stage_time_[l] = t_[l] + tab.c[s] * h_step_[l];
    if (running_[l]) ++evaluations_[l];
  }
  system.Derivative(stage_time_.data(), stage_.data(), k_[s].data(), ok_.data());
  for (int l = 0; l < L; ++l)
    if (running_[l] && !ok_[l]) Fail(l, IntegrationStatus::kDerivativeFailed, status);
}

// err_l^2 n = sum_i (h e_i / (atol + rtol max(|x_i|, |x_new_i|)))^2.
void EmbeddedRkLanes::ErrorEstimates(const double* x) {
  const auto& tab = *tableau_;
  const double* k[7];
  for (int j = 0; j < tab.stages; ++j) k[j] = k_[j].data();
  SquaredErrors(n_, lanes_, tab.stages, tab.e, k, x, stage_.data(), h_step_.data(), options_.absolute_tolerance,
                options_.relative_tolerance, error_.data());
}

// The first step of every active lane: its state must be finite and f(x)
// evaluable; the step size is the last proposal (the interval after Reset).
void EmbeddedRkLanes::Start(LaneOdeSystem& system, const double* t0, const double* t1, const double* x,
                            const std::uint8_t* active, IntegrationStatus* status) {
  const int L = lanes_;
  for (int l = 0; l < L; ++l) {
    running_[l] = active[l];
    h_step_[l] = 0.0;
    stage_time_[l] = t0[l];
    if (!active[l]) continue;
    last_error_[l].clear();
    if (!LaneFinite(x, l)) Fail(l, IntegrationStatus::kNonFinite, status);
    if (running_[l]) ++evaluations_[l];
  }
  system.Derivative(stage_time_.data(), x, k_[0].data(), ok_.data());
  for (int l = 0; l < L; ++l) {
    if (running_[l] && !ok_[l]) Fail(l, IntegrationStatus::kDerivativeFailed, status);
    t_[l] = t0[l];
    h_[l] = h_next_[l] > 0.0 ? h_next_[l] : t1[l] - t0[l];
    rejected_last_[l] = 0;
    steps_[l] = 0;
  }
}

// Each running lane's next step size, cut to its interval's end; false when
// no lane runs.
bool EmbeddedRkLanes::ProposeSteps(const double* t0, const double* t1, IntegrationStatus* status) {
  bool any = false;
  for (int l = 0; l < lanes_; ++l) {
    h_step_[l] = 0.0;
    if (!running_[l]) continue;
    if (steps_[l]++ >= options_.max_steps_per_interval) {
      char buffer[160];
      std::snprintf(buffer, sizeof buffer, "%ld steps taken in [%.6g, %.6g] s before reaching its end (t = %.9g s)",
                    options_.max_steps_per_interval, t0[l], t1[l], t_[l]);
      last_error_[l] = buffer;
      Fail(l, IntegrationStatus::kSolverFailed, status);
      continue;
    }
    const double remaining = t1[l] - t_[l];
    // Within 5% of the end: stretch to it rather than leave a sliver.
    to_end_[l] = 1.05 * h_[l] >= remaining;
    h_step_[l] = to_end_[l] ? remaining : h_[l];
    any = true;
  }
  return any;
}

// EmbeddedRkIntegrator::Integrate's step-size control for lane l.
void EmbeddedRkLanes::AcceptOrReject(int l, const double* t1, double* x, IntegrationStatus* status) {
  const int L = lanes_, last = tableau_->stages - 1;
  double err = std::sqrt(error_[l] / n_);
  if (!std::isfinite(err)) err = 1e10;  // overflow in a stage: reject hard
  const double factor = 0.9 * std::pow(err, exponent_);
  if (err > 1.0) {
    h_[l] = h_step_[l] * std::clamp(factor, 0.2, 0.9);
    rejected_last_[l] = 1;
    if (h_[l] < 1e-14 * std::max(1.0, std::abs(t_[l]))) {
      last_error_[l] = "step size underflow at t = " + std::to_string(t_[l]) + " s";
      Fail(l, IntegrationStatus::kSolverFailed, status);
    }
    return;
  }
  t_[l] = to_end_[l] ? t1[l] : t_[l] + h_step_[l];
  for (int i = 0; i < n_; ++i) {
    x[i * L + l] = stage_[i * L + l];
    k_[0][i * L + l] = k_[last][i * L + l];
  }
  const double h_new = h_step_[l] * std::clamp(factor, 0.2, rejected_last_[l] ? 1.0 : 5.0);
  h_[l] = to_end_[l] ? std::max(h_new, h_[l]) : h_new;
  rejected_last_[l] = 0;
  if (t_[l] < t1[l]) return;
  h_next_[l] = h_[l];
  status[l] = LaneFinite(x, l) ? IntegrationStatus::kSuccess : IntegrationStatus::kNonFinite;
  running_[l] = 0;
}

bool EmbeddedRkLanes::LaneFinite(const double* x, int l) const {
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(x[i * lanes_ + l])) return false;
  return true;
}

void EmbeddedRkLanes::Integrate(LaneOdeSystem& system, const double* t0, const double* t1, double* x,
                                const std::uint8_t* active, IntegrationStatus* status) {
  if (system.Dimension() != n_ || system.Lanes() != lanes_)
    throw std::invalid_argument("embedded rk lanes: the system's dimension or lanes differ from the integrator's");
  Start(system, t0, t1, x, active, status);
  while (ProposeSteps(t0, t1, status)) {
    for (int s = 1; s < tableau_->stages; ++s) EvaluateStage(system, x, s, status);
    // The last stage sits at the propagated solution (FSAL): stage_ is x_new.
    ErrorEstimates(x);
    for (int l = 0; l < lanes_; ++l)
      if (running_[l]) AcceptOrReject(l, t1, x, status);
  }
}

}  // namespace sera::solvers
