#include "sera/solvers/embedded_rk_lanes.h"

#include "sera/solvers/embedded_rk_step_control.h"

#include <algorithm>
#include <cmath>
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
  for (auto* v : {&t_, &t0_, &t1_, &h_, &h_step_, &h_next_, &stage_time_}) v->assign(lanes, 0.0);
  stage_.assign(lanes, 0);
  for (auto* v : {&running_, &to_end_, &rejected_last_, &ok_}) v->assign(lanes, 0);
  steps_.assign(lanes, 0);
  evaluations_.assign(lanes, 0);
  status_.assign(lanes, IntegrationStatus::kSuccess);
  last_error_.assign(lanes, std::string());
  const size_t values = static_cast<size_t>(n_) * lanes;
  for (int s = 0; s < tableau_->stages; ++s) k_[s].assign(values, 0.0);
  for (auto* v : {&x_, &point_, &f_, &error_sum_}) v->assign(values, 0.0);
  stage_lane_.assign(lanes, 0);
  group_terms_.assign((lanes + 7) / 8, 0);
  group_stages_.assign((lanes + 7) / 8, 0);
  error_norm_sums_.assign(lanes, 0.0);
  for (int s = 0; s < 8; ++s) {
    for (int j = 0; j < 6; ++j) {
      const bool term = s < tableau_->stages && j < s && tableau_->a[s][j] != 0.0;
      term_present_[j][s] = term ? -1 : 0;
      term_a_[j][s] = term ? tableau_->a[s][j] : 0.0;
    }
    error_e_[s] = s < tableau_->stages ? tableau_->e[s] : 0.0;
  }
}

void EmbeddedRkLanes::Reset(int lane) { h_next_.at(lane) = 0.0; }

void EmbeddedRkLanes::MoveLane(int from, int to) {
  if (from < 0 || from >= lanes_ || to < 0 || to >= lanes_ || running_[to])
    throw std::invalid_argument("embedded rk lanes: MoveLane needs two lanes, the target not running");
  if (from == to) return;
  for (auto* v : {&t_, &t0_, &t1_, &h_, &h_step_, &h_next_, &stage_time_}) (*v)[to] = (*v)[from];
  for (auto* v : {&running_, &to_end_, &rejected_last_, &ok_}) (*v)[to] = (*v)[from];
  stage_[to] = stage_[from];
  steps_[to] = steps_[from];
  evaluations_[to] = evaluations_[from];
  status_[to] = status_[from];
  last_error_[to] = std::move(last_error_[from]);
  last_error_[from].clear();
  const int L = lanes_;
  auto move_values = [&](LaneValues& v) {
    for (int i = 0; i < n_; ++i) v[i * L + to] = v[i * L + from];
  };
  for (auto* v : {&x_, &point_, &f_, &error_sum_}) move_values(*v);
  for (int s = 0; s < tableau_->stages; ++s) move_values(k_[s]);
  running_[from] = 0;
}

bool EmbeddedRkLanes::any_running() const {
  for (int l = 0; l < lanes_; ++l)
    if (running_[l]) return true;
  return false;
}

void EmbeddedRkLanes::Fail(int l, IntegrationStatus why) {
  status_[l] = why;
  running_[l] = 0;
}

namespace {

// The stage points' loop, compiled for AVX-512F and AVX2 beside the baseline
// and picked at load time (GCC function multi-versioning). The same IEEE
// operations in the same order on every path (no FMA contraction in this
// file), so the choice changes speed only.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SERA_LANE_LOOP __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SERA_LANE_LOOP
#endif

typedef double Lanes8 __attribute__((vector_size(64)));
typedef long long Mask8 __attribute__((vector_size(64)));

// table[s[l]] for each of eight lanes, s in 0..7 (one vpermpd with AVX-512):
// a lane's stage picks its coefficient from the tableau's column. (By
// reference: a 64-byte vector passed by value changes the ABI.)
template <typename V, typename E>
inline void Lookup(const E* table, const Mask8& s, V* out) {
  V t;
  std::memcpy(&t, table, sizeof t);
#if defined(__GNUC__) && !defined(__clang__)
  *out = __builtin_shuffle(t, s);
#else
  for (int i = 0; i < 8; ++i) (*out)[i] = t[s[i] & 7];
#endif
}

// point = x + (h a_s0) k_0 + (h a_s1) k_1 + ... per lane at its stage s
// (stage[l], 0 for f(x) and for lanes not running), adding only the terms
// present in stage s (present[j][s]), one after another, in
// EmbeddedRkIntegrator::TrialStep's order; the coefficients h a_sj are formed
// here from the tableau's columns a[j][s]. Eight lanes at a time stay in a
// vector register across the terms (GCC vector extension: one zmm with
// AVX-512, narrower registers elsewhere), up to the last term any of the
// eight has (terms[g] for group g).
SERA_LANE_LOOP void StagePoints(int n, int L, int count, const double* x, const double* const* k,
                                const long long* stage, const double* h, const double (*a)[8],
                                const long long (*present)[8], const int* terms, double* point) {
  const int L8 = std::min(L - L % 8, (count + 7) / 8 * 8);  // whole groups of eight up to count
  for (int l = 0; l < L8; l += 8) {
    const int used = terms[l / 8];
    Mask8 s;
    Lanes8 step, c[6];
    Mask8 m[6];
    std::memcpy(&s, stage + l, sizeof s);
    std::memcpy(&step, h + l, sizeof step);
    for (int j = 0; j < used; ++j) {
      Lanes8 a_j;
      Lookup(present[j], s, &m[j]);
      Lookup(a[j], s, &a_j);
      c[j] = step * a_j;
    }
    for (int i = 0; i < n; ++i) {
      Lanes8 v, kj;
      std::memcpy(&v, x + i * L + l, sizeof v);
      for (int j = 0; j < used; ++j) {
        std::memcpy(&kj, k[j] + i * L + l, sizeof kj);
        v = m[j] ? v + c[j] * kj : v;
      }
      std::memcpy(point + i * L + l, &v, sizeof v);
    }
  }
  for (int l = L8; l < count; ++l) {
    const long long s = stage[l];
    for (int i = 0; i < n; ++i) {
      double v = x[i * L + l];
      for (int j = 0; j < 6; ++j)
        if (present[j][s]) v += (h[l] * a[j][s]) * k[j][i * L + l];
      point[i * L + l] = v;
    }
  }
}

// The error sums and norms of a tick's derivatives, in one pass over the
// values: the error sum e_i = sum_j e_j k_j,i grown by the stage just
// stored, in the scalar integrator's order, (0 + e_0 k_0) + e_1 k_1 at stage
// 1, e += e_s k_s after, in each lane that stored its stage s (stage[l], -1
// for lanes that store nothing: not running, or f failed); and where a lane
// of the group ends its trial step (stage last; bit last of ends_in[g] for
// group g) the scaled error's sum of squares sums[l] = sum_i (h e_i / (atol
// + rtol max(|x_i|, |x_new,i|)))^2, in the scalar integrator's order per
// lane (only the lanes that end a trial step use theirs). Eight lanes at a
// time, the rest one by one.
SERA_LANE_LOOP void ErrorSums(int n, int L, int count, int last, const long long* stage, const int* stages_in,
                              const double* e, const double* f, const double* k0, double atol, double rtol,
                              const double* x, const double* point, const double* h, double* error_sum,
                              double* sums) {
  const int L8 = std::min(L - L % 8, (count + 7) / 8 * 8);
  const Mask8 magnitude = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                           0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  const double e0 = e[0];
  for (int l = 0; l < L8; l += 8) {
    const int bits = stages_in[l / 8];
    if ((bits & ~1) == 0) continue;  // no lane grows its error sum
    Mask8 s;
    std::memcpy(&s, stage + l, sizeof s);
    const Mask8 term = s >= 1, start = s == 1;
    Lanes8 w;
    Lookup(e, s & 7, &w);
    Lanes8 step, norm = {};
    std::memcpy(&step, h + l, sizeof step);
    const bool ends = (bits >> last) & 1;
    for (int i = 0; i < n; ++i) {
      Lanes8 fi, first, sum;
      std::memcpy(&fi, f + i * L + l, sizeof fi);
      std::memcpy(&first, k0 + i * L + l, sizeof first);
      std::memcpy(&sum, error_sum + i * L + l, sizeof sum);
      first = 0.0 + e0 * first;
      const Lanes8 v = (start ? first : sum) + w * fi;
      sum = term ? v : sum;
      std::memcpy(error_sum + i * L + l, &sum, sizeof sum);
      if (ends) {
        Lanes8 xi, pi;
        std::memcpy(&xi, x + i * L + l, sizeof xi);
        std::memcpy(&pi, point + i * L + l, sizeof pi);
        const Lanes8 ax = (Lanes8)((Mask8)xi & magnitude), ap = (Lanes8)((Mask8)pi & magnitude);  // fabs
        const Lanes8 larger = ax < ap ? ap : ax;  // std::max(ax, ap)
        const Lanes8 scale = atol + rtol * larger;
        const Lanes8 r = step * sum / scale;
        norm += r * r;
      }
    }
    if (ends) std::memcpy(sums + l, &norm, sizeof norm);
  }
  for (int l = L8; l < count; ++l) {
    const long long s = stage[l];
    if (s < 1) continue;
    for (int i = 0; i < n; ++i) {
      const double base = s == 1 ? 0.0 + e0 * k0[i * L + l] : error_sum[i * L + l];
      error_sum[i * L + l] = base + e[s] * f[i * L + l];
    }
    if (s != last) continue;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double scale = atol + rtol * std::max(std::abs(x[i * L + l]), std::abs(point[i * L + l]));
      const double r = h[l] * error_sum[i * L + l] / scale;
      sum += r * r;
    }
    sums[l] = sum;
  }
}

}  // namespace

void EmbeddedRkLanes::Begin(int l, double t0, double t1, const double* x_l) {
  const int L = lanes_;
  bool finite = true;
  for (int i = 0; i < n_; ++i) {
    x_[i * L + l] = x_l[i];
    finite = finite && std::isfinite(x_l[i]);
  }
  last_error_[l].clear();
  t0_[l] = t0, t1_[l] = t1, t_[l] = t0;
  h_[l] = h_next_[l] > 0.0 ? h_next_[l] : t1 - t0;
  h_step_[l] = 0.0;
  rejected_last_[l] = 0;
  steps_[l] = 0;
  stage_[l] = 0;
  running_[l] = 1;
  status_[l] = IntegrationStatus::kSuccess;
  if (!finite) Fail(l, IntegrationStatus::kNonFinite);
}

// Each lane's point for its pending stage: x for f(x) (stage 0), else
// x + sum_j (h a_sj) k_j in EmbeddedRkIntegrator::TrialStep's order.
void EmbeddedRkLanes::StageInputs(int count) {
  const auto& tab = *tableau_;
  const int L = lanes_, limit = std::min(L, (count + 7) / 8 * 8);
  for (int g = 0; g < (count + 7) / 8; ++g) group_terms_[g] = 0;
  for (int l = 0; l < limit; ++l) {  // lanes past count are not running: stage 0, x itself
    const int s = running_[l] ? stage_[l] : 0;
    stage_lane_[l] = s;
    group_terms_[l / 8] = std::max(group_terms_[l / 8], std::min(s, 6));  // stage s has terms j < s
    stage_time_[l] = t_[l] + tab.c[s] * h_step_[l];
  }
  const double* k[6];
  for (int j = 0; j < 6; ++j) k[j] = k_[std::min(j, tab.stages - 1)].data();
  StagePoints(n_, L, count, x_.data(), k, stage_lane_.data(), h_step_.data(), term_a_, term_present_,
              group_terms_.data(), point_.data());
}

void EmbeddedRkLanes::Tick(LaneOdeSystem& system) {
  if (system.Dimension() != n_ || system.Lanes() != lanes_)
    throw std::invalid_argument("embedded rk lanes: the system's dimension or lanes differ from the integrator's");
  int count = 0, running = 0;  // lanes up to the last running one; running among them
  for (int l = 0; l < lanes_; ++l)
    if (running_[l]) count = l + 1, ++running;
  ++ticks_;
  lanes_evaluated_ += count;
  lanes_running_ += running;
  StageInputs(count);
  system.DerivativeOfFirst(count, stage_time_.data(), point_.data(), f_.data(), ok_.data());
  StoreDerivatives(count);
}

// k_s = f for each running lane at its stage s, the error sum e_i = sum_j
// e_j k_j,i grown in j order as the scalar integrator sums it, the error
// norm of each trial step that ends, and the lane's next move.
void EmbeddedRkLanes::StoreDerivatives(int count) {
  const auto& tab = *tableau_;
  const int L = lanes_, last = tab.stages - 1, limit = std::min(L, (count + 7) / 8 * 8);
  for (int g = 0; g < (count + 7) / 8; ++g) group_stages_[g] = 0;
  // k_s = f lane by lane: only the one stage each lane stores. Not k_last:
  // no stage point uses it, and EndTrialStep takes the FSAL k_0 from f.
  const double* __restrict f = f_.data();
  for (int l = 0; l < limit; ++l) {
    const bool stores = running_[l] && ok_[l];
    const int s = stage_[l];
    stage_lane_[l] = stores ? s : -1;
    if (!stores) continue;
    group_stages_[l / 8] |= 1 << s;
    if (s == last) continue;
    double* __restrict ks = k_[s].data();
    for (int i = 0; i < n_; ++i) ks[i * L + l] = f[i * L + l];
  }
  ErrorSums(n_, L, count, last, stage_lane_.data(), group_stages_.data(), error_e_, f_.data(), k_[0].data(),
            options_.absolute_tolerance, options_.relative_tolerance, x_.data(), point_.data(), h_step_.data(),
            error_sum_.data(), error_norm_sums_.data());
  for (int l = 0; l < count; ++l) {
    if (!running_[l]) continue;
    ++evaluations_[l];
    if (!ok_[l]) {
      Fail(l, IntegrationStatus::kDerivativeFailed);
      continue;
    }
    const int s = stage_[l];
    if (s == 0) {  // f(x) of the interval's start
      ProposeStep(l);
    } else if (s < last) {
      stage_[l] = s + 1;
    } else {
      EndTrialStep(l);
    }
  }
}

// The next trial step of lane l, as EmbeddedRkIntegrator::Integrate's loop
// starts one: the step budget, then a step cut to the interval's end.
void EmbeddedRkLanes::ProposeStep(int l) {
  if (steps_[l]++ >= options_.max_steps_per_interval) {
    last_error_[l] = embedded_rk::TooManyStepsMessage(options_.max_steps_per_interval, t0_[l], t1_[l], t_[l]);
    Fail(l, IntegrationStatus::kSolverFailed);
    return;
  }
  const double remaining = t1_[l] - t_[l];
  to_end_[l] = embedded_rk::StretchesToEnd(h_[l], remaining);
  h_step_[l] = to_end_[l] ? remaining : h_[l];
  stage_[l] = 1;
}

// Lane l's trial step is complete (point_ holds x_new, FSAL): error, then
// EmbeddedRkIntegrator::Integrate's step-size control.
void EmbeddedRkLanes::EndTrialStep(int l) {
  const double err = embedded_rk::FiniteError(std::sqrt(error_norm_sums_[l] / n_));  // ErrorSums
  const double factor = embedded_rk::StepFactor(err, exponent_);
  if (err > 1.0) {
    h_[l] = embedded_rk::StepAfterReject(h_step_[l], factor);
    rejected_last_[l] = 1;
    if (embedded_rk::StepUnderflows(h_[l], t_[l])) {
      last_error_[l] = embedded_rk::StepUnderflowMessage(t_[l]);
      Fail(l, IntegrationStatus::kSolverFailed);
      return;
    }
    ProposeStep(l);
    return;
  }
  t_[l] = to_end_[l] ? t1_[l] : t_[l] + h_step_[l];
  const int L = lanes_;
  bool finite = true;
  const double* __restrict point = point_.data();
  const double* __restrict f = f_.data();  // k_last, this tick's f (not stored)
  double* __restrict x = x_.data();
  double* __restrict k0 = k_[0].data();
  for (int i = 0; i < n_; ++i) {
    x[i * L + l] = point[i * L + l];
    k0[i * L + l] = f[i * L + l];
    finite = finite && std::isfinite(point[i * L + l]);
  }
  h_[l] = embedded_rk::StepAfterAccept(h_step_[l], h_[l], factor, rejected_last_[l], to_end_[l]);
  rejected_last_[l] = 0;
  if (t_[l] < t1_[l]) {
    ProposeStep(l);
    return;
  }
  h_next_[l] = h_[l];
  status_[l] = finite ? IntegrationStatus::kSuccess : IntegrationStatus::kNonFinite;
  running_[l] = 0;
}

void EmbeddedRkLanes::Integrate(LaneOdeSystem& system, const double* t0, const double* t1, double* x,
                                const std::uint8_t* active, IntegrationStatus* status) {
  const int L = lanes_;
  double lane_x[64];
  std::vector<double> spill;  // dimensions above 64 (not the plant's)
  double* buffer = n_ <= 64 ? lane_x : (spill.resize(n_), spill.data());
  for (int l = 0; l < L; ++l) {
    running_[l] = 0;
    if (!active[l]) continue;
    for (int i = 0; i < n_; ++i) buffer[i] = x[i * L + l];
    Begin(l, t0[l], t1[l], buffer);
  }
  while (any_running()) Tick(system);
  for (int l = 0; l < L; ++l) {
    if (!active[l]) continue;
    for (int i = 0; i < n_; ++i) x[i * L + l] = x_[i * L + l];
    status[l] = status_[l];
  }
}

}  // namespace sera::solvers
