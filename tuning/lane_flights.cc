#include "sera/tuning/lane_flights.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include "sera/models/fixed_link_dynamics.h"
#include "sera/solvers/embedded_rk_lanes.h"
#include "sera/tuning/closed_loop_stepper.h"

namespace sera::tuning {
// Not anonymous: LaneFlights::Lanes (declared in the header) holds a PlantLanes.
namespace lane_flights_detail {

// ok[l] = 1 where lane l's na values of a and nb values of b are all finite.
// v * 0 is 0 for a finite v and NaN otherwise, so one sum per lane tells, in
// a loop that vectorises (compiled for AVX-512F and AVX2 beside the baseline).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
void FiniteLanes(int na, int nb, int lanes, int count, const double* a, const double* b, std::uint8_t* ok) {
  typedef double Lanes8 __attribute__((vector_size(64)));
  // Whole groups of eight up to count, each summed in a register.
  const int l8 = std::min(lanes - lanes % 8, (count + 7) / 8 * 8);
  typedef long long Mask8 __attribute__((vector_size(64)));
  for (int l = 0; l < l8; l += 8) {
    // Three sums (a's rows in two, b's), so the adds do not wait on one
    // another; a sum of zeros is zero in any order, a NaN stays NaN.
    Lanes8 even = {}, odd = {}, other = {}, v, u;
    int i = 0;
    for (; i + 1 < na; i += 2) {
      std::memcpy(&v, a + i * lanes + l, sizeof v);
      std::memcpy(&u, a + (i + 1) * lanes + l, sizeof u);
      even += v * 0.0;
      odd += u * 0.0;
    }
    for (; i < na; ++i) {
      std::memcpy(&v, a + i * lanes + l, sizeof v);
      even += v * 0.0;
    }
    for (int k = 0; k < nb; ++k) {
      std::memcpy(&v, b + k * lanes + l, sizeof v);
      other += v * 0.0;
    }
    const Mask8 finite = (even + odd) + other == 0.0;  // -1 where finite
    std::uint8_t flags[8];
    for (int j = 0; j < 8; ++j) flags[j] = static_cast<std::uint8_t>(finite[j] & 1);
    std::memcpy(ok + l, flags, static_cast<size_t>(std::min(8, count - l)));
  }
  for (int l = l8; l < count; ++l) {
    double sum = 0.0;
    for (int i = 0; i < na; ++i) sum += a[i * lanes + l] * 0.0;
    for (int i = 0; i < nb; ++i) sum += b[i * lanes + l] * 0.0;
    ok[l] = sum == 0.0 ? 1 : 0;
  }
}

// The plant without actuator lag for all lanes: x = [q, q'], x' = [q', q''],
// each lane with its own held input and its own payload (a flight's payload
// events change it); f fails where PlantDynamics::Derivative would (a
// non-finite state or derivative).
class PlantLanes final : public solvers::LaneOdeSystem {
 public:
  // disturbed: every lane carries an external wrench (the scenario's
  // disturbance), 6 values per lane; else none is passed at all. payloads:
  // those the lanes will carry besides the plant's own (its scenario's
  // events), built here so that no flight builds one.
  PlantLanes(const models::AerialManipulatorParameters& plant, int lanes, bool disturbed,
             const std::vector<double>& payloads)
      : plant_(plant),
        dofs_(plant.dofs()),
        lanes_(lanes),
        w_(static_cast<size_t>(plant.num_inputs()) * lanes),
        external_(disturbed ? static_cast<size_t>(6) * lanes : 0),
        plant_of_lane_(lanes, 0) {
    PlantFor(plant.payload_kg);
    for (double kg : payloads) PlantFor(kg);
  }
  int Dimension() const override { return 2 * dofs_; }
  int Lanes() const override { return lanes_; }
  // The inputs and wrench are held over an interval: f is a function of x.
  bool Autonomous() const override { return true; }
  double* inputs() { return w_.data(); }
  double* external() { return external_.empty() ? nullptr : external_.data(); }
  /// Lane l carries payload_kg from its next derivative on.
  void SetPayload(int l, double payload_kg) { plant_of_lane_[l] = PlantFor(payload_kg); }
  /// The plant lane l evaluates (its payload's), and its index among them.
  int PlantOfLane(int l) const { return plant_of_lane_[l]; }
  const models::FixedLinkDynamics& Dynamics(int plant) const { return dynamics_[plant]; }
  int NumPlants() const { return static_cast<int>(dynamics_.size()); }
  /// Lane `from`'s input, wrench and payload move to lane `to`.
  void MoveLane(int from, int to) {
    for (int i = 0; i < plant_.num_inputs(); ++i) w_[i * lanes_ + to] = w_[i * lanes_ + from];
    if (!external_.empty())
      for (int i = 0; i < 6; ++i) external_[i * lanes_ + to] = external_[i * lanes_ + from];
    plant_of_lane_[to] = plant_of_lane_[from];
  }

  void Derivative(const double* t, const double* x, double* x_dot, std::uint8_t* ok) override {
    DerivativeOfFirst(lanes_, t, x, x_dot, ok);
  }
  void DerivativeOfFirst(int count, const double*, const double* x, double* x_dot, std::uint8_t* ok) override {
    Evaluate(count, x, x_dot, ok, w_.data(), external(), plant_of_lane_.data());
  }
  // Where the lanes asked for fit in fewer batches than the first count
  // lanes do (a tick whose few lanes start an interval), they are gathered
  // side by side, evaluated, and their f and ok put back.
  void DerivativeOfLanes(const int* which, int n, int count, const double* t, const double* x, double* x_dot,
                         std::uint8_t* ok) override {
    const int width = models::FixedLinkDynamics::LaneWidth();
    if ((n + width - 1) / width >= (count + width - 1) / width) return DerivativeOfFirst(count, t, x, x_dot, ok);
    const int L = lanes_, inputs = plant_.num_inputs();
    if (gathered_x_.empty()) {
      gathered_x_.resize(static_cast<size_t>(2 * dofs_) * L);
      gathered_x_dot_.resize(gathered_x_.size());
      gathered_w_.resize(w_.size());
      gathered_external_.resize(external_.size());
      gathered_plant_.resize(L);
      gathered_ok_.resize(L);
    }
    for (int j = 0; j < n; ++j) {
      const int l = which[j];
      for (int i = 0; i < 2 * dofs_; ++i) gathered_x_[i * L + j] = x[i * L + l];
      for (int i = 0; i < inputs; ++i) gathered_w_[i * L + j] = w_[i * L + l];
      if (!external_.empty())
        for (int i = 0; i < 6; ++i) gathered_external_[i * L + j] = external_[i * L + l];
      gathered_plant_[j] = plant_of_lane_[l];
    }
    Evaluate(n, gathered_x_.data(), gathered_x_dot_.data(), gathered_ok_.data(), gathered_w_.data(),
             external_.empty() ? nullptr : gathered_external_.data(), gathered_plant_.data());
    for (int j = 0; j < n; ++j) {
      const int l = which[j];
      for (int i = 0; i < 2 * dofs_; ++i) x_dot[i * L + l] = gathered_x_dot_[i * L + j];
      ok[l] = gathered_ok_[j];
    }
  }

 private:
  // The dynamics of a payload, built once per value.
  int PlantFor(double payload_kg) {
    for (size_t k = 0; k < payloads_.size(); ++k)
      if (payloads_[k] == payload_kg) return static_cast<int>(k);
    models::AerialManipulatorParameters p = plant_;
    p.payload_kg = payload_kg;  // as PlantDynamics::SetPayload builds it
    payloads_.push_back(payload_kg);
    dynamics_.emplace_back(p);
    if (dynamics_.size() == 2) other_qdd_.resize(static_cast<size_t>(dofs_) * lanes_);
    return static_cast<int>(payloads_.size()) - 1;
  }
  // x' = [q', q''] of lanes [0, count) of x, with these inputs, wrenches and
  // payloads per lane; ok where x and x' are finite.
  void Evaluate(int count, const double* x, double* x_dot, std::uint8_t* ok, const double* w, const double* external,
                const int* plant_of_lane) {
    const size_t half = static_cast<size_t>(dofs_) * lanes_;
    // One copy of every lane's q' (not a call per row): the lanes past count
    // are not integrating this stage.
    std::memcpy(x_dot, x + half, half * sizeof(double));
    Accelerations(count, x, x + half, x_dot + half, w, external, plant_of_lane);
    // x' = [q', q'']: its first half is x's second half, checked with x.
    FiniteLanes(2 * dofs_, dofs_, lanes_, count, x, x_dot + half, ok);
  }
  // q'' of lanes [0, count): one pass where they all carry one payload; else
  // one per payload present, each lane taking its own payload's.
  void Accelerations(int count, const double* q, const double* qd, double* qdd, const double* w,
                     const double* external, const int* plant_of_lane) {
    const int first = plant_of_lane[0];
    dynamics_[first].AccelerationLanes(q, qd, w, qdd, lanes_, count, external);
    for (size_t k = 0; k < dynamics_.size(); ++k) {
      if (static_cast<int>(k) == first ||
          std::none_of(plant_of_lane, plant_of_lane + count, [&](int p) { return p == int(k); }))
        continue;
      dynamics_[k].AccelerationLanes(q, qd, w, other_qdd_.data(), lanes_, count, external);
      for (int l = 0; l < count; ++l)
        if (plant_of_lane[l] == static_cast<int>(k))
          for (int i = 0; i < dofs_; ++i) qdd[i * lanes_ + l] = other_qdd_[i * lanes_ + l];
    }
  }

  models::AerialManipulatorParameters plant_;
  int dofs_, lanes_;
  solvers::LaneValues w_;         // 4 + n inputs per lane
  solvers::LaneValues external_;  // 6 per lane when disturbed, else empty
  std::vector<double> payloads_;  // per plant: its payload
  std::vector<models::FixedLinkDynamics> dynamics_;
  std::vector<int> plant_of_lane_;
  solvers::LaneValues other_qdd_;  // q'' of another payload's lanes
  // DerivativeOfLanes' lanes side by side (sized at its first gather).
  solvers::LaneValues gathered_x_, gathered_x_dot_, gathered_w_, gathered_external_;
  std::vector<int> gathered_plant_;
  std::vector<std::uint8_t> gathered_ok_;
};

// The computed torque of the lanes whose controllers reached their sample on
// one tick (ClosedLoopStepper::BeginSample handed it out), in SIMD lanes:
// those whose model is the first one's are gathered side by side and go
// through one FixedLinkDynamics::InverseDynamicsLanes (bit-identical to each
// flight's own InverseDynamics); any other model computes its lane alone.
//
// A controller that measures its plant's state exactly, with the plant's own
// model, forms at its sample the very terms of M, C q' and G that the
// plant's f(x) at the interval's start needs: those are kept, and once the
// rest of the update has set the inputs, StartDerivatives gives the
// integrator that f from them (bit for bit what its phase 0 would evaluate),
// so the lane skips phase 0.
class TorqueLanes {
 public:
  TorqueLanes(int dofs, int lanes, int inputs)
      : dofs_(dofs),
        lanes_(lanes),
        inputs_(inputs),
        q_(static_cast<size_t>(dofs) * lanes),
        qd_(q_.size()),
        qdd_(q_.size()),
        force_(q_.size()),
        sin_(static_cast<size_t>(3) * lanes),
        cos_(sin_.size()),
        w_(static_cast<size_t>(inputs) * lanes),
        external_(static_cast<size_t>(6) * lanes),
        plant_qdd_(q_.size()),
        column_(lanes, -1),
        exact_(lanes, 0) {}

  /// Computes the forces of the steppers awaiting them (at most lanes of them).
  void Compute(const std::vector<ClosedLoopStepper*>& steppers) {
    if (steppers.empty()) return;
    // A copy of the first model, kept while the models stay the same: the
    // kernel reads its parameters throughout, and a flight that has just
    // taken its lane back from the pool has them out of cache.
    const models::FixedLinkDynamics* first = ModelOf(*steppers.front());
    if (!shared_ || !shared_->SameModel(*first)) {
      shared_.emplace(*first);
      plant_is_shared_.clear();
      kept_.resize(std::max(kept_.size(), static_cast<size_t>(shared_->KeptValuesPerLane()) * lanes_));
    }
    const models::FixedLinkDynamics* shared = &*shared_;
    int count = 0;
    bool any_exact = false;
    for (size_t k = 0; k < steppers.size(); ++k) {
      column_[k] = -1;
      exact_[k] = 0;
      const models::FixedLinkDynamics* model = ModelOf(*steppers[k]);
      if (model != first && !shared->SameModel(*model)) {
        Alone(k, *steppers[k], *model);
        continue;
      }
      const ClosedLoopStepper& s = *steppers[k];
      for (int i = 0; i < dofs_; ++i) {
        q_[i * lanes_ + count] = s.measured_q()[i];
        qd_[i * lanes_ + count] = s.measured_qd()[i];
        qdd_[i * lanes_ + count] = s.desired_acceleration()[i];
      }
      exact_[k] = MeasuresExactly(s);
      any_exact = any_exact || exact_[k];
      column_[k] = count++;
    }
    if (count > 0)
      shared->InverseDynamicsLanes(q_.data(), qd_.data(), qdd_.data(), force_.data(), sin_.data(), cos_.data(), lanes_,
                                   count, any_exact ? kept_.data() : nullptr);
  }
  /// Stepper k's forces (dofs values) and Euler sines and cosines.
  const double* force(size_t k) {
    const int c = column_[k];
    if (c < 0) return alone_force_[k].data();
    for (int i = 0; i < dofs_; ++i) out_[i] = force_[i * lanes_ + c];
    return out_;
  }
  models::FixedLinkDynamics::EulerSinCos euler(size_t k) const {
    const int c = column_[k];
    if (c < 0) return alone_euler_[k];
    models::FixedLinkDynamics::EulerSinCos e;
    for (int i = 0; i < 3; ++i) e.sin[i] = sin_[i * lanes_ + c], e.cos[i] = cos_[i * lanes_ + c];
    return e;
  }
  /// Steppers `which` of the last Compute, stepper k flying in lane
  /// lane_of[k], have just started their intervals: those whose terms were
  /// kept and whose lane's plant is the shared model get their f(x) from the
  /// kept terms and the plant's inputs; the others wait for phase 0.
  void StartDerivatives(const std::vector<ClosedLoopStepper*>& steppers, const std::vector<int>& lane_of,
                        const std::vector<size_t>& which, PlantLanes& plant, solvers::EmbeddedRkLanes& integrator) {
    const int L = lanes_;
    const double* external = plant.external();
    int count = 0;
    started_.clear();
    for (const size_t k : which) {
      const int c = column_[k], l = lane_of[k];
      if (c < 0 || !exact_[k] || !PlantIsShared(plant, plant.PlantOfLane(l))) continue;
      for (int i = 0; i < inputs_; ++i) w_[i * L + c] = plant.inputs()[i * L + l];
      if (external)
        for (int i = 0; i < 6; ++i) external_[i * L + c] = external[i * L + l];
      started_.push_back({k, l});
      count = std::max(count, c + 1);
    }
    if (started_.empty()) return;
    shared_->AccelerationFromKept(kept_.data(), w_.data(), plant_qdd_.data(), L, count,
                                  external ? external_.data() : nullptr);
    double f[2 * models::kMaxDofs];
    for (const auto& [k, l] : started_) {
      const double* x = steppers[k]->state().data();
      for (int i = 0; i < dofs_; ++i) f[i] = x[dofs_ + i], f[dofs_ + i] = plant_qdd_[i * L + column_[k]];
      integrator.GiveStartDerivative(l, f);  // refused (non-finite): the lane waits for phase 0
    }
  }

 private:
  static const models::FixedLinkDynamics* ModelOf(ClosedLoopStepper& s) { return s.controller().ComputedTorqueModel(); }
  // The controller's measurement is its plant's state, bit for bit.
  bool MeasuresExactly(const ClosedLoopStepper& s) const {
    const size_t bytes = static_cast<size_t>(dofs_) * sizeof(double);
    const double* x = s.state().data();
    return std::memcmp(x, s.measured_q().data(), bytes) == 0 &&
           std::memcmp(x + dofs_, s.measured_qd().data(), bytes) == 0;
  }
  // Whether the plant's dynamics are the shared model's (cached per plant
  // while the shared model stays).
  bool PlantIsShared(const PlantLanes& plant, int p) {
    if (plant_is_shared_.size() < static_cast<size_t>(plant.NumPlants())) plant_is_shared_.resize(plant.NumPlants(), -1);
    if (plant_is_shared_[p] < 0) plant_is_shared_[p] = plant.Dynamics(p).SameModel(*shared_) ? 1 : 0;
    return plant_is_shared_[p] == 1;
  }
  void Alone(size_t k, const ClosedLoopStepper& s, const models::FixedLinkDynamics& model) {
    if (alone_force_.size() <= k) alone_force_.resize(lanes_), alone_euler_.resize(lanes_);
    alone_force_[k].resize(dofs_);
    model.InverseDynamics(s.measured_q().data(), s.measured_qd().data(), s.desired_acceleration(),
                          alone_force_[k].data(), &alone_euler_[k]);
  }
  int dofs_, lanes_, inputs_;
  std::optional<models::FixedLinkDynamics> shared_;
  solvers::LaneValues q_, qd_, qdd_, force_, sin_, cos_;
  // StartDerivatives' inputs, wrenches and q'' by column, and the kept terms.
  solvers::LaneValues w_, external_, plant_qdd_, kept_;
  std::vector<int> column_;  // per stepper: its lane in the arrays, -1 when computed alone
  std::vector<std::uint8_t> exact_;  // per stepper: its terms are its plant's (kept)
  std::vector<signed char> plant_is_shared_;  // per plant: 1 its dynamics are shared_'s, 0 not, -1 unknown
  std::vector<std::pair<size_t, int>> started_;  // (stepper, lane) given f
  double out_[models::kMaxDofs] = {};
  std::vector<std::vector<double>> alone_force_;
  std::vector<models::FixedLinkDynamics::EulerSinCos> alone_euler_;
};

// The payloads a scenario's events give its flights.
std::vector<double> EventPayloads(const ClosedLoopSimulator& simulator) {
  std::vector<double> kg;
  for (const PayloadEvent& e : simulator.scenario().payload_events) kg.push_back(e.payload_kg);
  return kg;
}

solvers::EmbeddedRkOptions LaneOptions(const ClosedLoopSimulator& simulator) {
  solvers::EmbeddedRkOptions o = simulator.options().embedded_rk;
  o.method = simulator.options().integrator == IntegratorKind::kDp54 ? solvers::EmbeddedRkMethod::kDormandPrince54
                                                                      : solvers::EmbeddedRkMethod::kBogackiShampine32;
  return o;
}

}  // namespace lane_flights_detail

using lane_flights_detail::EventPayloads;
using lane_flights_detail::LaneOptions;
using lane_flights_detail::PlantLanes;
using lane_flights_detail::TorqueLanes;

struct LaneFlights::Lanes {
  struct Slot {
    int flight = -1;
    std::unique_ptr<Controller> controller;
    std::unique_ptr<ClosedLoopStepper> stepper;
    long evaluations_at_start = 0;
    int samples_at_start = 0;  // the sample the flight took this lane at
    bool piece_ends_at_event = false;  // the piece integrating ends at a payload event
  };
  Lanes(const ClosedLoopSimulator& simulator, int lanes)
      : plant(simulator.plant(), lanes, simulator.scenario().disturbance.active(), EventPayloads(simulator)),
        integrator(LaneOptions(simulator), lanes, plant.Dimension()),
        slots(lanes),
        torque(simulator.plant().dofs(), lanes, simulator.plant().num_inputs()) {}
  PlantLanes plant;
  solvers::EmbeddedRkLanes integrator;
  std::vector<Slot> slots;
  TorqueLanes torque;
};

bool LaneFlights::Supports(const ClosedLoopSimulator& simulator) {
  const SimulationOptions& o = simulator.options();
  const bool embedded = o.integrator == IntegratorKind::kDp54 || o.integrator == IntegratorKind::kBs32;
  return embedded && o.embedded_rk.fixed_steps_per_interval == 0 && !simulator.plant_options().actuator_lag.enabled();
}

int LaneFlights::DefaultLanes() { return 2 * models::FixedLinkDynamics::LaneWidth(); }

LaneFlights::Usage LaneFlights::usage() const {
  const solvers::EmbeddedRkLanes& i = lanes_->integrator;
  Usage u;
  u.ticks = i.ticks();
  u.offered = i.ticks() * static_cast<long>(lanes_->slots.size());
  u.evaluated = i.lanes_evaluated();
  u.running = i.lanes_running();
  u.waiting = i.lanes_waiting();
  u.phase0_ticks = i.phase0_ticks();
  u.phase0_running = i.phase0_lanes_running();
  u.given_starts = i.start_derivatives_given();
  return u;
}

LaneFlights::LaneFlights(const ClosedLoopSimulator& simulator, int lanes, bool record_trajectory)
    : simulator_(simulator), record_(record_trajectory) {
  if (!Supports(simulator))
    throw std::invalid_argument("lane flights: need an embedded pair (dp54, bs32) with error control and no actuator lag");
  if (lanes < 1 || lanes > 64)
    throw std::invalid_argument("lane flights: expected 1..64 lanes, got " + std::to_string(lanes));
  lanes_ = std::make_unique<Lanes>(simulator, lanes);
}

LaneFlights::~LaneFlights() = default;

// A flight set aside at a sample, with what it carries from lane to lane.
struct ParkedFlight {
  int flight = -1;
  double work_left = 0.0;  // its lane evaluations still to come, estimated (PoolRun::WorkLeft)
  std::unique_ptr<Controller> controller;
  std::unique_ptr<ClosedLoopStepper> stepper;
  long evaluations = 0;      // derivative evaluations so far
  double step_memory = 0.0;  // the integrator's step for its next interval
};

struct LaneFlights::Pool::State {
  int count = 0;
  std::function<bool()> stop;
  std::atomic<int> next{0};
  std::atomic<bool> closed{false};
  std::atomic<long> parks{0};

  bool Open() const { return !closed.load() && !(stop && stop()); }
  bool NewLeft() const { return next.load() < count && Open(); }
  // The next new flight, -1 when none is left.
  int TakeNew() {
    if (!Open()) return -1;
    const int f = next.fetch_add(1);
    return f < count ? f : -1;
  }
};

// One flier's parked flights. They stay with the flier that parked them:
// their controllers and steppers stay in that core's caches (taken up by
// another core, every one of a flight's first samples missed them), and
// the threads still end together, since each takes new flights from the
// pool as fast as its lanes free.
class ParkedFlights {
 public:
  bool empty() const { return parked_.empty(); }
  // The most work left of any of them, -1 when none is parked.
  double most_left() const { return most_left_; }
  void Park(ParkedFlight&& f) {
    most_left_ = std::max(most_left_, f.work_left);
    parked_.push_back(std::move(f));
  }
  // The first parked of those with the most work left.
  ParkedFlight TakeMostLeft() {
    size_t best = 0;
    for (size_t k = 1; k < parked_.size(); ++k)
      if (parked_[k].work_left > parked_[best].work_left) best = k;
    ParkedFlight f = std::move(parked_[best]);
    parked_.erase(parked_.begin() + static_cast<std::ptrdiff_t>(best));
    most_left_ = -1.0;
    for (const ParkedFlight& p : parked_) most_left_ = std::max(most_left_, p.work_left);
    return f;
  }

 private:
  std::vector<ParkedFlight> parked_;
  double most_left_ = -1.0;
};

LaneFlights::Pool::Pool(int count, std::function<bool()> stop) : state_(std::make_unique<State>()) {
  if (count < 0) throw std::invalid_argument("lane flights: a pool needs count >= 0");
  state_->count = count;
  state_->stop = std::move(stop);
}
LaneFlights::Pool::~Pool() = default;
void LaneFlights::Pool::Close() { state_->closed.store(true); }
int LaneFlights::Pool::count() const { return state_->count; }
long LaneFlights::Pool::parks() const { return state_->parks.load(); }

std::vector<SimulationResult> LaneFlights::Fly(int count, const ControllerFactory& make_controller) {
  std::vector<SimulationResult> results(count);
  Pool pool(count);
  FlyPool(pool, make_controller, &results);
  return results;
}

// One FlyPool call: a flier's lanes flying a pool's flights, each lane on
// its own schedule (one that ends its interval controls its next sample at
// once instead of waiting for the slowest lane), the flights taking turns.
class LaneFlights::PoolRun {
 public:
  PoolRun(LaneFlights& flier, Pool::State& pool, const ControllerFactory& make_controller,
          std::vector<SimulationResult>& results, const std::function<void(int)>& done, const EndsEarly& ends_early)
      : simulator_(flier.simulator_),
        record_(flier.record_),
        z_(*flier.lanes_),
        pool_(pool),
        make_controller_(make_controller),
        results_(results),
        done_(done),
        ends_early_(ends_early),
        L_(static_cast<int>(z_.slots.size())),
        inputs_(simulator_.plant().num_inputs()),
        samples_(simulator_.scenario().num_samples()),
        slice_(std::max(1, (samples_ + kSlices - 1) / kSlices)) {}

  void Fly() {
    Refill();
    for (;;) {
      if (drained_ && AnyWaiting()) Refill();
      if (!z_.integrator.any_running()) {
        if (!AnyWaiting()) break;
        Refill();
        continue;
      }
      if (drained_) Pack();  // every lane with a flight is running here
      z_.integrator.Tick(z_.plant);
      for (int l : z_.integrator.stopped()) PieceDone(l);
      Launch(at_sample_);
    }
  }

 private:
  // Whether a flight waits (a stopped or closed pool hands none out, parked
  // ones included).
  bool ParkedWaiting() const { return !parked_.empty() && pool_.Open(); }
  bool AnyWaiting() const { return pool_.NewLeft() || ParkedWaiting(); }
  // Lane l's flight's evaluations per sample so far (0 before its first).
  double Rate(int l) const {
    const Lanes::Slot& slot = z_.slots[l];
    const int k = slot.stepper->sample_index();
    const long flown = z_.integrator.derivative_evaluations(l) - slot.evaluations_at_start;
    return k > 0 ? static_cast<double>(flown) / k : 0.0;
  }
  // Its lane evaluations still to come, estimated: its samples left at its rate so far.
  double WorkLeft(int l) const { return Rate(l) * (samples_ - z_.slots[l].stepper->sample_index()); }
  // A new flight's, at the mean evaluations per sample of the flights
  // measured so far (infinite before any: new flights go first).
  double NewWorkLeft() const {
    return rates_ > 0 ? rate_sum_ / static_cast<double>(rates_) * samples_ : std::numeric_limits<double>::infinity();
  }

  // Lane l takes the waiting flight with the most work left, if any: a new
  // one unless a parked one has more.
  void Assign(int l) {
    Lanes::Slot& slot = z_.slots[l];
    slot.stepper.reset();
    slot.controller.reset();
    slot.flight = -1;
    const bool parked = ParkedWaiting();
    const int flight = !parked || NewWorkLeft() >= parked_.most_left() ? pool_.TakeNew() : -1;
    if (flight >= 0) {
      slot.flight = flight;
      slot.controller = make_controller_(slot.flight);
      slot.stepper = std::make_unique<ClosedLoopStepper>(simulator_, *slot.controller, record_);
      z_.integrator.Reset(l);
      slot.evaluations_at_start = z_.integrator.derivative_evaluations(l);
      slot.samples_at_start = 0;
    } else if (parked) {
      ParkedFlight p = parked_.TakeMostLeft();
      slot.flight = p.flight;
      slot.controller = std::move(p.controller);
      slot.stepper = std::move(p.stepper);
      z_.integrator.SetStepMemory(l, p.step_memory);
      slot.evaluations_at_start = z_.integrator.derivative_evaluations(l) - p.evaluations;
      slot.samples_at_start = slot.stepper->sample_index();
    } else {
      drained_ = true;  // until another lane parks a flight
    }
  }
  // Lane l's flight, at a sample, has flown a slice more since it took the
  // lane while a flight with more work left waits: it gives the lane up. So
  // the flights that last advance together, and a slow one (many
  // evaluations per sample) keeps its lane while faster ones take turns.
  bool GivesWay(int l) {
    const Lanes::Slot& slot = z_.slots[l];
    const int k = slot.stepper->sample_index();
    if (k <= slot.samples_at_start || k % slice_ != 0 || k >= samples_) return false;
    const double rate = Rate(l), left = rate * (samples_ - k);  // WorkLeft(l)
    rate_sum_ += rate;
    ++rates_;
    return (pool_.NewLeft() && NewWorkLeft() > left) || (ParkedWaiting() && parked_.most_left() > left);
  }
  // Lane l's flight is at a slice's end and its caller ends it there.
  bool EndsHere(int l) const {
    const ClosedLoopStepper& s = *z_.slots[l].stepper;
    const int k = s.sample_index();
    return ends_early_ && !s.finished() && k > 0 && k < samples_ && k % slice_ == 0 && ends_early_(s);
  }
  void Park(int l) {
    Lanes::Slot& slot = z_.slots[l];
    ParkedFlight p;
    p.flight = slot.flight;
    p.work_left = WorkLeft(l);
    p.evaluations = z_.integrator.derivative_evaluations(l) - slot.evaluations_at_start;
    p.step_memory = z_.integrator.step_memory(l);
    p.controller = std::move(slot.controller);
    p.stepper = std::move(slot.stepper);
    parked_.Park(std::move(p));
    pool_.parks.fetch_add(1);
  }
  void Harvest(int l) {
    Lanes::Slot& slot = z_.slots[l];
    SimulationResult& r = results_[slot.flight];
    r = slot.stepper->Result();
    r.derivative_evaluations = z_.integrator.derivative_evaluations(l) - slot.evaluations_at_start;
    if (done_) done_(slot.flight);
  }
  // Lane l's flight ends the interval the integrator has just finished.
  void EndInterval(int l) {
    z_.slots[l].stepper->EndInterval(z_.integrator.states() + l, L_, z_.integrator.status(l), z_.integrator.Name(),
                                     z_.integrator.last_error(l));
  }
  // Lane l starts integrating its interval's next piece from x_l (the whole
  // interval unless a payload event splits it) with the piece's payload;
  // false where the integrator ended it at once (a non-finite state).
  bool BeginPiece(int l, const double* x_l) {
    Lanes::Slot& slot = z_.slots[l];
    ClosedLoopStepper& s = *slot.stepper;
    const double end = s.PieceEnd();
    slot.piece_ends_at_event = end < s.interval_end();
    z_.plant.SetPayload(l, s.plant().payload_kg());
    z_.integrator.Begin(l, s.piece_start(), end, x_l);
    return z_.integrator.running(l);
  }
  // Lane l's flight integrates the interval after its sample; false where
  // the integrator ended it at once (the lane then ends it and is at its
  // next sample).
  bool StartInterval(int l) {
    const ClosedLoopStepper& s = *z_.slots[l].stepper;
    for (int i = 0; i < inputs_; ++i) z_.plant.inputs()[i * L_ + l] = s.applied_input()[i];
    if (double* external = z_.plant.external())
      for (int i = 0; i < 6; ++i) external[i * L_ + l] = s.plant().disturbance()[i];
    if (BeginPiece(l, s.state().data())) return true;
    EndInterval(l);
    return false;
  }
  // Lane l's flight measures and checks its next sample and updates its
  // controller up to the inverse dynamics; a lane whose flight has ended or
  // given way takes the next waiting flight. False: the lane is empty.
  bool BeginSample(int l) {
    Lanes::Slot& slot = z_.slots[l];
    while (slot.flight >= 0) {
      if (EndsHere(l)) {
        slot.stepper->Stop("ended early by its caller");
        Harvest(l);
      } else if (GivesWay(l)) {
        Park(l);
      } else if (slot.stepper->BeginSample(true)) {
        return true;
      } else {
        Harvest(l);
      }
      Assign(l);
    }
    return false;
  }
  // Lane l's sample ends (its controller's update done, recorded) and its
  // interval starts; true where the lane is at a sample again (a new flight,
  // or an interval the integrator ended at once).
  bool EndSample(int l, const double* force, const models::FixedLinkDynamics::EulerSinCos* euler) {
    Lanes::Slot& slot = z_.slots[l];
    if (!slot.stepper->EndSample(force, euler)) {
      Harvest(l);
      Assign(l);
      return true;
    }
    return !StartInterval(l);
  }
  // The lanes at a sample launch their next intervals: their controllers
  // run up to the inverse dynamics one by one, the inverse dynamics of all of
  // them together (TorqueLanes), then the rest of each; a lane that is at a
  // sample again goes round once more.
  void Launch(std::vector<int>& lanes) {
    while (!lanes.empty()) {
      again_.clear(), batch_.clear(), steppers_.clear();
      for (int l : lanes) {
        if (!BeginSample(l)) continue;
        ClosedLoopStepper& s = *z_.slots[l].stepper;
        if (s.awaits_forces()) {
          batch_.push_back(l);
          steppers_.push_back(&s);
        } else if (EndSample(l, nullptr, nullptr)) {
          again_.push_back(l);
        }
      }
      z_.torque.Compute(steppers_);
      started_.clear();
      for (size_t k = 0; k < batch_.size(); ++k) {
        const models::FixedLinkDynamics::EulerSinCos euler = z_.torque.euler(k);
        if (EndSample(batch_[k], z_.torque.force(k), &euler)) {
          again_.push_back(batch_[k]);
        } else {
          started_.push_back(k);
        }
      }
      z_.torque.StartDerivatives(steppers_, batch_, started_, z_.plant, z_.integrator);
      lanes.swap(again_);
    }
  }
  // Lane l's integrator has stopped: a piece that reached its payload event
  // hands over to the next piece (the event applied); otherwise the interval
  // ends and the lane is at its next sample.
  void PieceDone(int l) {
    Lanes::Slot& slot = z_.slots[l];
    while (slot.piece_ends_at_event && z_.integrator.status(l) == solvers::IntegrationStatus::kSuccess) {
      slot.stepper->EndPiece(z_.integrator.states() + l, L_);
      if (BeginPiece(l, slot.stepper->state().data())) return;
    }
    EndInterval(l);
    at_sample_.push_back(l);
  }
  // Once the pool is empty, flights move down into the lanes that freed, so
  // the running lanes stay at the front and the integrator evaluates only the
  // batches that hold one (the tail of a generation costs what it flies).
  void Pack() {
    int free = 0;
    for (int from = L_ - 1; from > free; --from) {
      if (z_.slots[from].flight < 0) continue;
      while (free < from && z_.slots[free].flight >= 0) ++free;
      if (free == from) break;
      z_.integrator.MoveLane(from, free);
      z_.plant.MoveLane(from, free);
      z_.slots[free] = std::move(z_.slots[from]);
      z_.slots[from] = Lanes::Slot{};
    }
  }
  // The empty lanes take the flights waiting (another lane may have parked
  // one since they emptied), and launch.
  void Refill() {
    drained_ = false;
    for (int l = 0; l < L_; ++l) {
      if (z_.slots[l].flight >= 0) continue;
      Assign(l);
      if (z_.slots[l].flight >= 0) at_sample_.push_back(l);
    }
    Launch(at_sample_);
  }

  const ClosedLoopSimulator& simulator_;
  const bool record_;
  Lanes& z_;
  Pool::State& pool_;
  const ControllerFactory& make_controller_;
  std::vector<SimulationResult>& results_;
  const std::function<void(int)>& done_;
  const EndsEarly& ends_early_;
  const int L_, inputs_, samples_, slice_;  // lanes, plant inputs, samples a flight, samples a slice
  ParkedFlights parked_;
  double rate_sum_ = 0.0;  // evaluations per sample of the flights measured at slice ends
  long rates_ = 0;
  bool drained_ = false;
  std::vector<int> at_sample_, again_, batch_;
  std::vector<size_t> started_;  // of batch_, those whose interval started
  std::vector<ClosedLoopStepper*> steppers_;
};

void LaneFlights::FlyPool(Pool& shared, const ControllerFactory& make_controller,
                          std::vector<SimulationResult>* results, const std::function<void(int)>& done,
                          const EndsEarly& ends_early) {
  if (static_cast<int>(results->size()) != shared.state_->count)
    throw std::invalid_argument("lane flights: results must be sized to the pool's count");
  PoolRun(*this, *shared.state_, make_controller, *results, done, ends_early).Fly();
}

}  // namespace sera::tuning
