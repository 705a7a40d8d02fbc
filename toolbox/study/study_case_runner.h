#pragma once
// The CaseRunner of `sera study`: each method runs through the same library
// functions as the single-case commands. NSGA-II through TuneCase (the
// function under `sera tune`, with its checkpoint in the case folder),
// the NLopt and Ipopt ε-sweeps through tuning::RunEpsilonSweep (as `sera
// compare --fronts`) on the case's simulation budget, and MPC through
// RunMethod("mpc") of `sera compare`, scored with the tuning objectives.

#include "sera/toolbox/study/study_runner.h"

namespace sera::toolbox {

class TuningCaseRunner final : public CaseRunner {
 public:
  CaseOutcome Run(const Study& study, const StudyCase& c, const std::filesystem::path& folder, int threads,
                  const std::atomic<bool>* stop) override;
};

/// The starting gains of a seeded sweep: manual set 4 with every gain g_i
/// scaled by exp(spread u_i), u_i uniform in [-1, 1) from RandomStream(seed,
/// 0, 0), clipped to [lower, upper]; set 4 itself for spread 0 or seed 0.
Eigen::VectorXd SweepStart(int num_links, double spread, std::uint64_t seed, const Eigen::VectorXd& lower,
                           const Eigen::VectorXd& upper);

}  // namespace sera::toolbox
