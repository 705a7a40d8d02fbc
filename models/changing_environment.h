#pragma once
// Environments whose changeable part s^e moves on its own between the
// robot's tasks (seed ch. 3, §3.5.1): the changes are "the opponent's
// actions" m = 1..M of §3.5.2, explicit and enumerable.

#include <memory>
#include <string>
#include <vector>

#include "sera/models/discrete_environment.h"

namespace sera::models {

// A DiscreteEnvironment plus an environment state s^e (what the opponent
// moves, e.g. which block waits at which pick position) and the finite set of
// changes m = 1..M that the opponent can apply to it.
//
// The class has no randomness: the caller draws whether and which change
// happens (value of learning draws them with a seeded generator) and calls
// ApplyChange(). A robot never reads environment_state() of the real
// environment directly; it observes it by acting (the experiment decides what
// the robot has seen). A copy set to the robot's believed s^e
// (SetEnvironmentState) is the robot's model of the world, which value of
// learning plans in.
//
//   models::DynamicBlockStacking env;                   // A@1, B@2, C@3, D@4
//   std::vector<int> before = env.environment_state();  // {0, 1, 2, 3}
//   env.ApplyChange(1);                                  // swap positions 1 and 2
//   int m = models::IdentifyChange(env, before, env.environment_state());  // 1
class ChangingEnvironment : public DiscreteEnvironment {
 public:
  // M, the number of the opponent's actions.
  virtual int num_changes() const = 0;
  // Applies change m, 1 <= m <= num_changes(); throws std::invalid_argument
  // otherwise.
  virtual void ApplyChange(int m) = 0;
  // "swap positions 1 and 2" for reports.
  virtual std::string ChangeLabel(int m) const = 0;
  // s^e as integers (for blocks: the block at each pick position).
  virtual std::vector<int> environment_state() const = 0;
  // Sets s^e; throws std::invalid_argument if it is not a valid s^e.
  virtual void SetEnvironmentState(const std::vector<int>& state) = 0;
  // A fixed-length encoding of an s^e for the learned environment models
  // (for blocks: one-hot of the block at each position).
  virtual std::vector<double> EnvironmentFeatures(const std::vector<int>& state) const = 0;
  virtual std::unique_ptr<ChangingEnvironment> CloneChanging() const = 0;
};

// Which change led from s^e `before` to `after`: 0 if they are equal, the
// first m with ApplyChange(m)(before) == after, or -1 if no single change
// does. Leaves `env` untouched (works on a copy).
int IdentifyChange(const ChangingEnvironment& env, const std::vector<int>& before,
                   const std::vector<int>& after);

}  // namespace sera::models
