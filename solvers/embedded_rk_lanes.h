#pragma once
// EmbeddedRkIntegrator's pairs for many systems side by side ("lanes", value
// i of lane l at [i * lanes + l]): each lane integrates its own interval with
// its own step size, error control and step-size memory, in exactly the
// arithmetic of EmbeddedRkIntegrator (same operations, same order), so a
// lane's result is bit-identical to integrating that system alone whenever
// the lane system's derivative is bit-identical to the single one. The stages
// of all lanes are evaluated together, one call of the lane system per stage
// (where SIMD pays); a lane that has reached its interval's end, failed or is
// not active is masked: it rides along and its values are ignored, so a
// diverged lane never touches the others.
//
// The lanes move in step: each tick evaluates one stage s (the phase) in
// every lane that waits for it, so a stage point is x plus exactly stage s's
// terms, and f goes straight into k_s. A lane that starts an interval waits
// for phase 0 (f(x)); one that starts another trial step (FSAL, or after a
// rejection) waits for phase 1 while phase 0 runs for the others. Phases no
// running lane waits for are skipped. Waiting changes when a lane's stages
// are evaluated, never what they compute.
//
//   EmbeddedRkLanes dp({.relative_tolerance = 1e-8}, 8, system.Dimension());
//   dp.Integrate(system, t0, t1, x, active, status);   // per-lane arrays

#include <cstddef>
#include <cstdint>
#include <new>
#include <string>
#include <vector>

#include "sera/solvers/embedded_rk_integrator.h"
#include "sera/solvers/embedded_rk_step_control.h"

namespace sera::solvers {

/// An allocator whose blocks start on a 64-byte boundary (a cache line, one
/// AVX-512 register): lane arrays with a stride that is a multiple of eight
/// lanes then load and store eight lanes without splitting a line.
template <typename T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <typename U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t{64}); }
  template <typename U>
  bool operator==(const CacheLineAllocator<U>&) const { return true; }
};
/// Lane values on cache lines (see CacheLineAllocator).
using LaneValues = std::vector<double, CacheLineAllocator<double>>;

/// x' = f(t, x) for Lanes() systems of one dimension, side by side.
class LaneOdeSystem {
 public:
  virtual ~LaneOdeSystem() = default;
  virtual int Dimension() const = 0;
  virtual int Lanes() const = 0;
  /// Whether f does not depend on t: the integrator then forms no stage
  /// times and passes t = null to the calls below.
  virtual bool Autonomous() const { return false; }
  /// Writes f(t[l], x_l) for every lane; ok[l] = 0 where lane l's f cannot
  /// be evaluated (non-finite state or derivative), else 1.
  virtual void Derivative(const double* t, const double* x, double* x_dot, std::uint8_t* ok) = 0;
  /// The same where only lanes [0, count) need f and ok (the others are not
  /// integrating); a system may skip the rest. By default it evaluates all.
  virtual void DerivativeOfFirst(int count, const double* t, const double* x, double* x_dot, std::uint8_t* ok) {
    (void)count;
    Derivative(t, x, x_dot, ok);
  }
  /// The same where only the n lanes `which` (increasing, all below count)
  /// need f and ok; a system may evaluate them side by side in fewer
  /// batches than lanes [0, count) take. By default DerivativeOfFirst(count).
  virtual void DerivativeOfLanes(const int* which, int n, int count, const double* t, const double* x, double* x_dot,
                                 std::uint8_t* ok) {
    (void)which, (void)n;
    DerivativeOfFirst(count, t, x, x_dot, ok);
  }
};

class EmbeddedRkLanes {
 public:
  /// Adaptive pairs only (options.fixed_steps_per_interval == 0). Throws
  /// std::invalid_argument for invalid options, lanes < 1 or dimension < 1.
  EmbeddedRkLanes(const EmbeddedRkOptions& options, int lanes, int dimension);

  /// Advances lane l from t0[l] to t1[l] (> t0[l]) in place where active[l]
  /// and writes its status[l]; other lanes are left as they are. No heap
  /// allocation.
  void Integrate(LaneOdeSystem& system, const double* t0, const double* t1, double* x, const std::uint8_t* active,
                 IntegrationStatus* status);

  // The same, one derivative evaluation at a time, each lane on its own
  // schedule: a lane that reaches the end of its interval need not wait for
  // the others (Integrate is Begin for each active lane, then Tick until no
  // lane runs). Each lane's arithmetic is the same either way.
  /// Lane l starts integrating [t0, t1] from x_l (n values); a non-finite
  /// x_l ends it at once with kNonFinite.
  void Begin(int l, double t0, double t1, const double* x_l);
  /// Lane l, which Begin has just started, takes f(x_l) of its start from
  /// the caller instead of waiting for phase 0: f_l (n values, finite) must
  /// be what the system would give there, bit for bit (a caller that has
  /// formed most of it already, such as a controller's inverse dynamics at
  /// the same state). It counts as one derivative evaluation of the lane,
  /// and the lane's first trial step is proposed at once. False, with
  /// nothing changed, where the lane is not waiting for phase 0 or f_l is
  /// not finite: it then waits for phase 0 as before.
  bool GiveStartDerivative(int l, const double* f_l);
  /// One derivative evaluation, of the next phase's stage, for every running
  /// lane that waits for that stage; a lane may finish its interval (or
  /// fail) in it.
  void Tick(LaneOdeSystem& system);
  /// Whether lane l is integrating an interval.
  bool running(int l) const { return running_[l] != 0; }
  /// The lanes that stopped running (finished their interval or failed) in
  /// the last Tick, in increasing order.
  const std::vector<int>& stopped() const { return stopped_; }
  /// Whether any lane is.
  bool any_running() const;
  /// Lane l's status and state (n values at [i * lanes + l]) once it is not running.
  IntegrationStatus status(int l) const { return status_[l]; }
  const double* states() const { return x_.data(); }
  /// Lane l forgets its step-size memory (a new flight in that lane).
  void Reset(int lane);
  /// Lane l's step-size memory: the step its next interval starts with (0:
  /// none, the whole interval is tried first); set it to carry a system's
  /// integration over from another lane or integrator.
  double step_memory(int lane) const { return h_next_[lane]; }
  void SetStepMemory(int lane, double h) { h_next_[lane] = h; }
  /// Lane `from`'s whole integration (state, stages, step, memory, counts)
  /// moves to lane `to`, which must not be running; `from` then is not. The
  /// arithmetic is lane by lane, so the move changes no result; it lets a
  /// caller pack its running lanes at the front, where Tick evaluates only
  /// lanes up to the last running one.
  void MoveLane(int from, int to);

  int lanes() const { return lanes_; }
  long derivative_evaluations(int lane) const { return evaluations_[lane]; }
  /// Tick() calls so far: ticks() * lanes() lane evaluations were paid for,
  /// the sum of derivative_evaluations of them did work.
  long ticks() const { return ticks_; }
  /// Over all ticks: lanes handed to the system (up to the last one doing
  /// work), lanes doing work (evaluating their stage) among them, and lanes
  /// integrating an interval but waiting for their stage's phase among them.
  long lanes_evaluated() const { return lanes_evaluated_; }
  long lanes_running() const { return lanes_running_; }
  long lanes_waiting() const { return lanes_waiting_; }
  /// Of those, the ticks of phase 0 (f(x) of the lanes starting an interval,
  /// while the others wait) and the lanes that evaluated in them.
  long phase0_ticks() const { return phase0_ticks_; }
  long phase0_lanes_running() const { return phase0_running_; }
  /// Outside the ticks: the f(x) of an interval's start given by the caller
  /// (GiveStartDerivative), one per lane that took it.
  long start_derivatives_given() const { return start_derivatives_given_; }
  /// The message of lane l's last kSolverFailed, empty otherwise.
  const std::string& last_error(int lane) const { return last_error_[lane]; }
  /// As EmbeddedRkIntegrator::Name() for the same options.
  const std::string& Name() const { return name_; }

 private:
  void StageInputs(int phase, int count, bool times);
  void StoreDerivatives(int phase, int count);
  // At the last phase: which lanes accept their trial step, and x_new, k_0 =
  // f put in place for them (AcceptInPlace).
  void AcceptSteps(int count);
  void ProposeStep(int l);
  void EndTrialStep(int l);
  void Fail(int l, IntegrationStatus why);

  EmbeddedRkOptions options_;
  const EmbeddedRkIntegrator::Tableau* tableau_;
  int lanes_, n_;
  std::string name_;
  // Per lane: interval, step, stage it waits for (0: f(x) of the interval's
  // start, 1..stages-1: that stage of the trial step).
  LaneValues t_, t0_, t1_, h_, h_step_, h_next_, stage_time_;
  std::vector<int> stage_;
  std::vector<std::uint8_t> running_, to_end_, rejected_last_, ok_;
  // Per lane, this tick: -1 where it evaluates the phase's stage, else 0;
  // and the lanes that do, in order.
  std::vector<long long> evaluates_;
  std::vector<int> evaluating_, stopped_;
  std::vector<long> steps_, evaluations_;
  std::vector<IntegrationStatus> status_;
  std::vector<std::string> last_error_;
  // Per value and lane: state, stage derivatives k_0..k_{stages-2} (the last
  // stage's is f of the tick that ends the trial step, never stored), the
  // stage point, f of phases 0 and last.
  LaneValues x_, k_[7], point_, f_;
  // Per stage s: its terms j < s with a_sj != 0, in order.
  std::vector<int> terms_[7];
  // Per lane: the scaled error's sum of squares of the trial step it ends this tick.
  LaneValues error_norm_sums_;
  // Per lane, at the last phase: its trial step's step-size factor, and
  // whether it accepts the step (x and k_0 then already hold x_new and f).
  LaneValues factor_;
  std::vector<std::uint8_t> accepts_;
  embedded_rk::StepFactor factors_;
  int phase_ = 0;  // the stage the next tick evaluates, unless no running lane waits for it
  long ticks_ = 0, lanes_evaluated_ = 0, lanes_running_ = 0, lanes_waiting_ = 0;
  long phase0_ticks_ = 0, phase0_running_ = 0, start_derivatives_given_ = 0;
};

}  // namespace sera::solvers
