#pragma once
// The bare right-hand side in SIMD lanes, timed at states near the
// default's start: the arithmetic a flight cannot do without, which the
// throughput benches set the flights against. Header-only, for the bench
// programs alone.
#include <vector>

#include "bench/bench_common.h"
#include "sera/models/fixed_link_dynamics.h"
#include "sera/solvers/embedded_rk_lanes.h"
#include "sera/toolbox/config/simulation_config.h"

namespace sera::bench {

// `lanes` states near the default's start, side by side: q = q_0 + 1e-3 l,
// q' = 0.1, the inputs zero but the collective at hover.
struct LaneStates {
  int dofs, inputs;
  solvers::LaneValues q, qd, w;
};
inline LaneStates HoverLanes(const toolbox::SimulationConfig& config, int lanes) {
  LaneStates s;
  s.dofs = static_cast<int>(config.scenario.initial_q.size());
  s.inputs = s.dofs - 2;
  s.q.assign(s.dofs * lanes, 0.0), s.qd.assign(s.dofs * lanes, 0.1), s.w.assign(s.inputs * lanes, 0.0);
  for (int i = 0; i < s.dofs; ++i)
    for (int l = 0; l < lanes; ++l) s.q[i * lanes + l] = config.scenario.initial_q[i] + 1e-3 * l;
  for (int l = 0; l < lanes; ++l) s.w[l] = config.plant.total_mass_kg() * config.plant.gravity_mps2;  // f_z of hover
  return s;
}

// Nanoseconds per state of the bare right-hand side in `lanes` SIMD lanes
// (FixedLinkDynamics::AccelerationLanes, all lanes running) at states near
// the default's initial hover: the arithmetic a flight cannot do without.
// Its arrays start on cache lines, as the pool's (solvers::LaneValues). The
// median of 5 timed loops: one loop that an interrupt lands in reads 25 %
// high (seen once: 51.6 ns against 39.6–40.5).
inline double LaneRightHandSideNs(const toolbox::SimulationConfig& config, int lanes) {
  const models::FixedLinkDynamics dynamics(config.plant);
  LaneStates s = HoverLanes(config, lanes);
  solvers::LaneValues &q = s.q, &qd = s.qd, &w = s.w, qdd(s.dofs * lanes);
  const int calls = 200000 / lanes;
  std::vector<double> ns;
  for (int r = 0; r < 5; ++r)
    ns.push_back(NanosecondsPer(calls, [&](int) {
                   q[0] += 1e-12;
                   dynamics.AccelerationLanes(q.data(), qd.data(), w.data(), qdd.data(), lanes);
                 }) /
                 lanes);
  return Median(ns);
}

}  // namespace sera::bench
