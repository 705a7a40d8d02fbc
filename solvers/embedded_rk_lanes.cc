#include "sera/solvers/embedded_rk_lanes.h"

#include "sera/solvers/embedded_rk_step_control.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sera::solvers {

EmbeddedRkLanes::EmbeddedRkLanes(const EmbeddedRkOptions& options, int lanes, int dimension)
    : options_(options),
      lanes_(lanes),
      n_(dimension),
      factors_(-1.0 / (EmbeddedRkIntegrator::TableauOf(options.method).embedded_order + 1)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (options_.fixed_steps_per_interval != 0)
    throw std::invalid_argument("embedded rk lanes: adaptive steps only (fixed_steps_per_interval 0)");
  if (lanes < 1) throw std::invalid_argument("embedded rk lanes: expected >= 1 lanes, got " + std::to_string(lanes));
  if (dimension < 1) throw std::invalid_argument("embedded rk lanes: expected dimension >= 1");
  tableau_ = &EmbeddedRkIntegrator::TableauOf(options_.method);
  name_ = EmbeddedRkIntegrator(options_).Name();
  for (auto* v : {&t_, &t0_, &t1_, &h_, &h_step_, &h_next_, &stage_time_}) v->assign(lanes, 0.0);
  stage_.assign(lanes, 0);
  for (auto* v : {&running_, &to_end_, &rejected_last_, &ok_}) v->assign(lanes, 0);
  steps_.assign(lanes, 0);
  evaluations_.assign(lanes, 0);
  status_.assign(lanes, IntegrationStatus::kSuccess);
  last_error_.assign(lanes, std::string());
  const size_t values = static_cast<size_t>(n_) * lanes;
  for (int s = 0; s < tableau_->stages - 1; ++s) k_[s].assign(values, 0.0);  // not the last stage's
  for (auto* v : {&x_, &point_, &f_}) v->assign(values, 0.0);
  evaluates_.assign(lanes, 0);
  evaluating_.reserve(lanes);
  stopped_.reserve(lanes);
  error_norm_sums_.assign(lanes, 0.0);
  factor_.assign(lanes, 0.0);
  accepts_.assign(lanes, 0);

  for (int st = 1; st < tableau_->stages; ++st)
    for (int j = 0; j < st; ++j)
      if (tableau_->a[st][j] != 0.0) terms_[st].push_back(j);  // TrialStep's terms, in its order
  for (int st = 1; st < tableau_->stages; ++st)
    if (terms_[st].empty() || terms_[st].size() > 6)  // StagePoints' range
      throw std::logic_error("embedded rk lanes: stage " + std::to_string(st) + " has " +
                             std::to_string(terms_[st].size()) + " terms, expected 1..6");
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
  for (auto* v : {&x_, &point_, &f_}) move_values(*v);
  for (int s = 0; s < tableau_->stages - 1; ++s) move_values(k_[s]);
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
  stopped_.push_back(l);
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

// point = x + (h a_s0) k_0 + (h a_s1) k_1 + ... over stage s's Terms terms
// (k[t], a[t] for t < Terms, in EmbeddedRkIntegrator::TrialStep's order,
// which skips a_sj = 0) in every lane up to count, the coefficient h a_sj
// formed per lane from its own step h. Eight lanes at a time stay in a
// vector register across the terms (GCC vector extension: one zmm with
// AVX-512, narrower registers elsewhere), the rest one by one. Terms is a
// constant, so the loop over the terms unrolls without a test per term.
template <int Terms>
inline __attribute__((always_inline)) void StagePointsOf(int n, int L, int count, const double* x,
                                                         const double* const* k, const double* a, const double* h,
                                                         double* point) {
  const int L8 = std::min(L - L % 8, (count + 7) / 8 * 8);  // whole groups of eight up to count
  // The terms' arrays in locals: the stores to point could alias k's
  // entries, so the compiler would load each pointer again for every row.
  const double* kt[Terms];
  for (int t = 0; t < Terms; ++t) kt[t] = k[t];
  for (int l = 0; l < L8; l += 8) {
    Lanes8 step, c[Terms];
    std::memcpy(&step, h + l, sizeof step);
    for (int t = 0; t < Terms; ++t) c[t] = step * a[t];
    for (int i = 0; i < n; ++i) {
      Lanes8 v, kj;
      std::memcpy(&v, x + i * L + l, sizeof v);
      for (int t = 0; t < Terms; ++t) {
        std::memcpy(&kj, kt[t] + i * L + l, sizeof kj);
        v = v + c[t] * kj;
      }
      std::memcpy(point + i * L + l, &v, sizeof v);
    }
  }
  for (int l = L8; l < count; ++l)
    for (int i = 0; i < n; ++i) {
      double v = x[i * L + l];
      for (int t = 0; t < Terms; ++t) v += (h[l] * a[t]) * kt[t][i * L + l];
      point[i * L + l] = v;
    }
}

// StagePointsOf for 1..6 terms (the constructor checks that every stage has that many).
SERA_LANE_LOOP void StagePoints(int n, int L, int count, const double* x, const double* const* k, const double* a,
                                int terms, const double* h, double* point) {
  switch (terms) {
    case 1: return StagePointsOf<1>(n, L, count, x, k, a, h, point);
    case 2: return StagePointsOf<2>(n, L, count, x, k, a, h, point);
    case 3: return StagePointsOf<3>(n, L, count, x, k, a, h, point);
    case 4: return StagePointsOf<4>(n, L, count, x, k, a, h, point);
    case 5: return StagePointsOf<5>(n, L, count, x, k, a, h, point);
    case 6: return StagePointsOf<6>(n, L, count, x, k, a, h, point);
  }
}

// The scaled error's sum of squares of every lane up to count at its last
// stage, sums[l] = sum_i (h e_i / (atol + rtol max(|x_i|, |x_new,i|)))^2,
// x_new the last stage point, from the error e_i = sum_j e_j k_j,i formed
// as the scalar integrator forms it ((0 + e_0 k_0) + e_1 k_1 + ..., every j
// in order; k[j] for j < stages, the last stage's f last), all at once here
// rather than stage by stage. Eight lanes at a time, the rest one by one.
SERA_LANE_LOOP void ErrorNorms(int n, int L, int count, int stages, const double* e, const double* const* k,
                               double atol, double rtol, const double* x, const double* point, const double* h,
                               double* sums) {
  const int L8 = std::min(L - L % 8, (count + 7) / 8 * 8);
  const Mask8 magnitude = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL,
                           0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
  const double* ks[7];  // in locals, as StagePointsOf's
  for (int j = 0; j < stages; ++j) ks[j] = k[j];
  for (int l = 0; l < L8; l += 8) {
    Lanes8 step, norm = {};
    std::memcpy(&step, h + l, sizeof step);
    for (int i = 0; i < n; ++i) {
      Lanes8 sum = {}, kj;  // 0.0 + e_0 k_0 + ...
      for (int j = 0; j < stages; ++j) {
        std::memcpy(&kj, ks[j] + i * L + l, sizeof kj);
        sum = sum + e[j] * kj;
      }
      Lanes8 xi, pi;
      std::memcpy(&xi, x + i * L + l, sizeof xi);
      std::memcpy(&pi, point + i * L + l, sizeof pi);
      const Lanes8 ax = (Lanes8)((Mask8)xi & magnitude), ap = (Lanes8)((Mask8)pi & magnitude);  // fabs
      const Lanes8 larger = ax < ap ? ap : ax;  // std::max(ax, ap)
      const Lanes8 scale = atol + rtol * larger;
      const Lanes8 r = step * sum / scale;
      norm += r * r;
    }
    std::memcpy(sums + l, &norm, sizeof norm);
  }
  for (int l = L8; l < count; ++l) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      double ei = 0.0;
      for (int j = 0; j < stages; ++j) ei += e[j] * k[j][i * L + l];
      const double scale = atol + rtol * std::max(std::abs(x[i * L + l]), std::abs(point[i * L + l]));
      const double r = h[l] * ei / scale;
      sum += r * r;
    }
    sums[l] = sum;
  }
}

// to = from in the lanes up to count where take[l] (-1), else to as it was.
SERA_LANE_LOOP void CopyWhere(int n, int L, int count, const long long* take, const double* from, double* to) {
  const int L8 = std::min(L - L % 8, (count + 7) / 8 * 8);
  for (int l = 0; l < L8; l += 8) {
    Mask8 m;
    std::memcpy(&m, take + l, sizeof m);
    for (int i = 0; i < n; ++i) {
      Lanes8 a, b;
      std::memcpy(&a, from + i * L + l, sizeof a);
      std::memcpy(&b, to + i * L + l, sizeof b);
      b = m ? a : b;
      std::memcpy(to + i * L + l, &b, sizeof b);
    }
  }
  for (int l = L8; l < count; ++l)
    if (take[l])
      for (int i = 0; i < n; ++i) to[i * L + l] = from[i * L + l];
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
  if (!finite) {  // ended at once, not by a Tick (so not in stopped())
    status_[l] = IntegrationStatus::kNonFinite;
    running_[l] = 0;
  }
}

// The phase's stage times t + c_s h in the lanes up to count (unless the
// system is autonomous), and for s > 0 the stage points x + sum_j (h a_sj)
// k_j (phase 0 evaluates f at x itself).
void EmbeddedRkLanes::StageInputs(int phase, int count, bool times) {
  const auto& tab = *tableau_;
  const int L = lanes_, limit = std::min(L, (count + 7) / 8 * 8);
  const double c = tab.c[phase];
  if (times)
    for (int l = 0; l < limit; ++l) stage_time_[l] = t_[l] + c * h_step_[l];
  if (phase == 0) return;
  const std::vector<int>& terms = terms_[phase];
  const double* k[6];
  double a[6];
  for (size_t t = 0; t < terms.size(); ++t) k[t] = k_[terms[t]].data(), a[t] = tab.a[phase][terms[t]];
  StagePoints(n_, L, count, x_.data(), k, a, static_cast<int>(terms.size()), h_step_.data(), point_.data());
}

bool EmbeddedRkLanes::GiveStartDerivative(int l, const double* f_l) {
  if (l < 0 || l >= lanes_ || !running_[l] || stage_[l] != 0) return false;
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(f_l[i])) return false;
  const int L = lanes_;
  for (int i = 0; i < n_; ++i) k_[0][i * L + l] = f_l[i];
  ++evaluations_[l];
  ++start_derivatives_given_;
  ProposeStep(l);  // the first of the interval: within any step budget (>= 1)
  return true;
}

void EmbeddedRkLanes::Tick(LaneOdeSystem& system) {
  if (system.Dimension() != n_ || system.Lanes() != lanes_)
    throw std::invalid_argument("embedded rk lanes: the system's dimension or lanes differ from the integrator's");
  ++ticks_;
  stopped_.clear();
  // The first phase from phase_ on that a running lane waits for: one pass
  // a phase finds its lanes and counts the running lanes up to its last one.
  const int stages = tableau_->stages;
  int phase = phase_, running_to_last = 0;
  evaluating_.clear();
  for (int d = 0; d < stages && evaluating_.empty(); ++d) {
    phase = (phase_ + d) % stages;
    int running = 0;
    for (int l = 0; l < lanes_; ++l) {
      const bool evaluates = running_[l] && stage_[l] == phase;
      evaluates_[l] = evaluates ? -1 : 0;
      running += running_[l];
      if (evaluates) evaluating_.push_back(l), running_to_last = running;
    }
  }
  if (evaluating_.empty()) return;  // no lane runs
  const int count = evaluating_.back() + 1;
  lanes_waiting_ += running_to_last - static_cast<long>(evaluating_.size());
  lanes_running_ += static_cast<long>(evaluating_.size());
  if (phase == 0) {
    ++phase0_ticks_;
    phase0_running_ += static_cast<long>(evaluating_.size());
  }
  lanes_evaluated_ += count;
  const bool times = !system.Autonomous();
  StageInputs(phase, count, times);
  const double* t = times ? stage_time_.data() : nullptr;
  // f goes straight into k_s; phase 0's and the last stage's into f_. Phase
  // 0 is the only one waited through (the lanes starting an interval
  // evaluate f(x) while the others wait for phase 1), and its f is used by
  // its evaluating lanes alone (a waiting lane keeps its k_0), so the system
  // may evaluate just those; a later stage goes into k_s of every lane up to
  // count, all of which evaluate it.
  const int last = tableau_->stages - 1;
  double* f = phase > 0 && phase < last ? k_[phase].data() : f_.data();
  if (phase == 0) {
    system.DerivativeOfLanes(evaluating_.data(), static_cast<int>(evaluating_.size()), count, t, x_.data(), f,
                             ok_.data());
  } else {
    system.DerivativeOfFirst(count, t, point_.data(), f, ok_.data());
  }
  StoreDerivatives(phase, count);
  phase_ = (phase + 1) % stages;
}

// After the phase's f: k_0 = f where the phase is 0, the error norms of the
// trial steps that end at the last, then each evaluating lane's next move.
void EmbeddedRkLanes::StoreDerivatives(int phase, int count) {
  const auto& tab = *tableau_;
  const int L = lanes_, last = tab.stages - 1;
  if (phase == 0) {
    CopyWhere(n_, L, count, evaluates_.data(), f_.data(), k_[0].data());
  } else if (phase == last) {
    const double* k[7];
    for (int j = 0; j < last; ++j) k[j] = k_[j].data();
    k[last] = f_.data();
    ErrorNorms(n_, L, count, tab.stages, tab.e, k, options_.absolute_tolerance, options_.relative_tolerance,
               x_.data(), point_.data(), h_step_.data(), error_norm_sums_.data());
    AcceptSteps(count);
  }
  for (int l = 0; l < count; ++l) {
    if (!evaluates_[l]) continue;
    ++evaluations_[l];
    if (!ok_[l]) {
      Fail(l, IntegrationStatus::kDerivativeFailed);
      continue;
    }
    if (phase == 0) {  // f(x) of the interval's start
      ProposeStep(l);
    } else if (phase < last) {
      stage_[l] = phase + 1;
    } else {
      EndTrialStep(l);
    }
  }
}

// Each lane's trial-step error and step-size factor, and x = x_new, k_0 = f
// (FSAL) for the lanes that accept it. Where most lanes accept (a tick of
// lanes in step), the arrays trade places (x_ with point_, k_0 with f_: no
// copy) and the other lanes take their x and k_0 back one by one; else the
// accepting lanes copy theirs in, one by one. Either way every lane ends
// with the same values.
void EmbeddedRkLanes::AcceptSteps(int count) {
  const int L = lanes_;
  int accepting = 0;
  for (int l = 0; l < L; ++l) {
    accepts_[l] = 0;
    if (l >= count || !evaluates_[l] || !ok_[l]) continue;
    const double err = embedded_rk::FiniteError(std::sqrt(error_norm_sums_[l] / n_));
    accepts_[l] = err <= 1.0 ? 1 : 0;
    accepting += accepts_[l];
    // The step-size factor (its pow) here, in one loop over the lanes, not
    // between each lane's other work.
    factor_[l] = accepts_[l] ? factors_.Accepted(err, rejected_last_[l]) : factors_.Rejected(err);
  }
  auto take = [&](LaneValues& to, const LaneValues& from, int l) {
    for (int i = 0; i < n_; ++i) to[i * L + l] = from[i * L + l];
  };
  if (2 * accepting > L) {
    std::swap(x_, point_);
    std::swap(k_[0], f_);
    for (int l = 0; l < L; ++l) {
      if (accepts_[l]) continue;
      take(x_, point_, l);  // a lane not stepping keeps its state (a stopped one its result)
      if (running_[l]) take(k_[0], f_, l);
    }
  } else {
    for (int l = 0; l < L; ++l) {
      if (!accepts_[l]) continue;
      take(x_, point_, l);
      take(k_[0], f_, l);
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

// Lane l's trial step is complete (AcceptSteps has decided it, formed its
// step-size factor, and put x_new and k_0 = f in place where it accepts):
// EmbeddedRkIntegrator::Integrate's step-size control.
void EmbeddedRkLanes::EndTrialStep(int l) {
  if (!accepts_[l]) {
    h_[l] = embedded_rk::StepAfterReject(h_step_[l], factor_[l]);
    rejected_last_[l] = 1;
    if (embedded_rk::StepUnderflows(h_[l], t_[l])) {
      last_error_[l] = embedded_rk::StepUnderflowMessage(t_[l]);
      Fail(l, IntegrationStatus::kSolverFailed);
      return;
    }
    ProposeStep(l);
    return;
  }
  t_[l] = to_end_[l] ? t1_[l] : t_[l] + h_step_[l];  // x and k_0 hold x_new and f (AcceptSteps)
  const int L = lanes_;
  const double* x = x_.data();
  h_[l] = embedded_rk::StepAfterAccept(h_step_[l], h_[l], factor_[l], to_end_[l]);
  rejected_last_[l] = 0;
  if (t_[l] < t1_[l]) {
    ProposeStep(l);
    return;
  }
  // As the scalar integrator, only the interval's end state is checked.
  bool finite = true;
  for (int i = 0; i < n_; ++i) finite = finite && std::isfinite(x[i * L + l]);
  h_next_[l] = h_[l];
  status_[l] = finite ? IntegrationStatus::kSuccess : IntegrationStatus::kNonFinite;
  running_[l] = 0;
  stopped_.push_back(l);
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
