#pragma once
// Many flights of one closed loop side by side in SIMD lanes: each lane holds
// one flight (its own controller, stepper, metrics and step-size memory);
// every control sample, the lanes' controllers run one by one and the plant's
// right-hand side is integrated for all lanes together
// (solvers::EmbeddedRkLanes over FixedLinkDynamics::AccelerationLanes). A
// lane whose flight ends (completed, diverged, integrator failure) is masked
// and takes the next flight waiting, so lanes stay full.
//
// Every flight's result is bit-identical to ClosedLoopSimulator::Run with the
// same controller (the same arithmetic, lane by lane; tested), except
// wall_time_s, which counts the time from the flight's first sample in a
// lane to its last (time parked while other flights took turns included). So
// results depend neither on the lane count, nor on which flights share a
// batch, nor on the thread count of whoever calls.
//
// Supported: the embedded pairs (dp54, bs32) with error control and a plant
// without actuator lag; otherwise Supports() is false and callers fly one at
// a time. A scenario's disturbance (held per interval), sensor noise and
// payload events fly in lanes, bit-identical too: each lane carries its own
// flight's payload, an event splits the lane's interval at its time as Step
// does, and a tick whose lanes carry several payloads evaluates q'' once per
// payload present.
//
//   if (LaneFlights::Supports(simulator)) {
//     LaneFlights lanes(simulator, LaneFlights::DefaultLanes(), false);
//     auto results = lanes.Fly(count, [&](int i) { return MakeController(i); });
//   }

#include <functional>
#include <memory>
#include <vector>

#include "sera/tuning/closed_loop_simulator.h"

namespace sera::tuning {

class ClosedLoopStepper;

class LaneFlights {
 public:
  using ControllerFactory = std::function<std::unique_ptr<Controller>(int flight)>;

  /// Whether the simulator's integrator and plant can fly in lanes.
  static bool Supports(const ClosedLoopSimulator& simulator);
  /// Two SIMD batches of the widest instruction set this CPU runs (16 with
  /// AVX-512, 8 with AVX2, 4 with SSE2).
  static int DefaultLanes();

  /// simulator must outlive this and Supports(simulator); lanes in 1..64.
  /// Throws std::invalid_argument otherwise.
  LaneFlights(const ClosedLoopSimulator& simulator, int lanes, bool record_trajectory);
  ~LaneFlights();

  /// The flights of one closed loop shared by several fliers (one per
  /// thread, each with that loop's simulator), thread-safe: flights
  /// 0..count-1 are handed out once each, in order.
  class Pool {
   public:
    /// stop, when given, is asked before each flight is handed out (true:
    /// none is, from then on; those in lanes finish, parked ones stay parked).
    explicit Pool(int count, std::function<bool()> stop = nullptr);
    ~Pool();
    /// Hands out nothing more (a flier failed).
    void Close();
    int count() const;
    /// Times a flier parked a flight so far (see FlyPool).
    long parks() const;

   private:
    friend class LaneFlights;
    struct State;
    std::unique_ptr<State> state_;
  };

  /// Flies flights 0..count-1, flight i with make_controller(i) (called from
  /// this thread, when a lane takes the flight); result i is flight i's.
  /// An exception from a controller propagates.
  std::vector<SimulationResult> Fly(int count, const ControllerFactory& make_controller);
  /// Flies the pool's flights with the other fliers of the pool: whenever a
  /// lane is free it takes the waiting flight with the most work left, and
  /// writes a flight's result to (*results)[flight], which the caller sized
  /// to the pool's count. So no lane waits for another thread's share. A
  /// flight's work left is its samples left at its evaluations per sample so
  /// far; a new flight's, a whole flight at the mean of those measured (new
  /// flights go first until one is). The flights a flier took take turns in
  /// its lanes: a flight reaching the end of a slice of its samples (one of
  /// kSlices) is parked, with its controller, stepper and step-size memory,
  /// whenever a flight with more work left waits, and the lane takes that
  /// one. So the flights that last advance together, a slow one (many
  /// evaluations per sample) keeps its lane, and the tail, where lanes empty
  /// one by one, is about one slice long, not one flight (the longest
  /// flight itself bounds it from below). Where and when a flight flies
  /// changes none of its results (bit-identical). A stopped pool hands out
  /// nothing more, so a flier's parked flights then stay unflown.
  /// done(flight), when given, is called (from this thread) once flight's
  /// result is written. ends_early, when given, is asked at each slice's
  /// end (samples k of a flight with k a multiple of the slice, 0 < k < K,
  /// the same for every flight whatever its lane or turn): true ends the
  /// flight there (ClosedLoopStepper::Stop, status kStopped), so a caller
  /// that knows a flight's verdict from its first samples saves the rest.
  using EndsEarly = std::function<bool(const ClosedLoopStepper&)>;
  void FlyPool(Pool& pool, const ControllerFactory& make_controller, std::vector<SimulationResult>* results,
               const std::function<void(int)>& done = nullptr, const EndsEarly& ends_early = nullptr);
  /// The slices of a flight's samples in FlyPool's turns.
  static constexpr int kSlices = 8;

  /// Work of the right-hand side so far, in lane evaluations: once the pool
  /// is empty, flights move down into freed lanes and only lanes up to the
  /// last running one are evaluated (the system rounds that up to whole
  /// SIMD batches), so evaluated falls below offered.
  struct Usage {
    long ticks = 0;      ///< one derivative evaluation of the lanes each
    long offered = 0;    ///< ticks x lanes
    long evaluated = 0;  ///< lanes handed to the right-hand side
    long running = 0;    ///< of those, lanes whose flight used the result
    long waiting = 0;    ///< of those, lanes whose flight waits for its stage's phase
    long phase0_ticks = 0;    ///< of the ticks, those of phase 0 (the intervals' first f)
    long phase0_running = 0;  ///< lanes whose flight used them
    /// Outside the ticks: intervals' first f formed from their controllers'
    /// kept terms (EmbeddedRkLanes::GiveStartDerivative), one lane each.
    long given_starts = 0;
  };
  Usage usage() const;

 private:
  struct Lanes;
  class PoolRun;  // one FlyPool call's state and steps
  const ClosedLoopSimulator& simulator_;
  bool record_;
  std::unique_ptr<Lanes> lanes_;
};

}  // namespace sera::tuning
