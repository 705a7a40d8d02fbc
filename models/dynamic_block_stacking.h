#pragma once
// The dynamic block stacking of seed §3.6.1 (Figure 3.1): block stacking with
// ch. 3's rewards whose blocks swap pick positions between tasks.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sera/models/block_stacking.h"
#include "sera/models/changing_environment.h"

namespace sera::models {

// Four fixed pick positions 1-4 hold blocks A-D, initially A@1 ... D@4; the
// robot does not know which block is where until it picks. Action i picks
// from position i (0-based here, 1-based in labels) and places the block on
// the target stack. Rewards (BlockStackingConfig::Chapter3): A-B-C-D 1,
// A-B-D-C 0.8, A-C-B-D 0.6, A-D-C-B 0.4, A not at the bottom a failure (-1),
// every other order and move 0.
//
// The opponent's actions are the swaps of two positions' blocks, m = 1..M
// with M = n(n-1)/2 (6 for four blocks) in the order (1,2), (1,3), (1,4),
// (2,3), (2,4), (3,4). s^e is the block at each position. Which swap
// happens, and when (probability p_e per time step in §3.6.1), the caller
// draws.
//
//   models::DynamicBlockStacking env;
//   env.Reset();
//   env.ApplyChange(1);               // A and B swap: A@2, B@1
//   models::StepResult r = env.Step(0);   // picks B first: a failure
class DynamicBlockStacking final : public ChangingEnvironment {
 public:
  explicit DynamicBlockStacking(const BlockStackingConfig& config = BlockStackingConfig::Chapter3());

  const BlockStacking& blocks() const { return blocks_; }
  // The two 0-based positions that change m swaps.
  std::pair<int, int> swapped_positions(int m) const;

  // ChangingEnvironment
  int num_changes() const override { return static_cast<int>(swaps_.size()); }
  void ApplyChange(int m) override;
  std::string ChangeLabel(int m) const override;
  std::vector<int> environment_state() const override;
  void SetEnvironmentState(const std::vector<int>& state) override;
  std::vector<double> EnvironmentFeatures(const std::vector<int>& state) const override;
  std::unique_ptr<ChangingEnvironment> CloneChanging() const override {
    return std::make_unique<DynamicBlockStacking>(*this);
  }

  // DiscreteEnvironment, forwarded to the block stacking.
  std::string name() const override { return "dynamic-blocks"; }
  int num_states() const override { return blocks_.num_states(); }
  int num_actions() const override { return blocks_.num_actions(); }
  int start_state() const override { return blocks_.start_state(); }
  int state() const override { return blocks_.state(); }
  ActionMask available_actions(int state) const override { return blocks_.available_actions(state); }
  double failure_reward() const override { return blocks_.failure_reward(); }
  StepResult Step(int action) override { return blocks_.Step(action); }
  void Reset() override { blocks_.Reset(); }
  bool StepBack(const SafeStep& step) override { return blocks_.StepBack(step); }
  StepResult Simulate(int state, int action) const override { return blocks_.Simulate(state, action); }
  std::unique_ptr<DiscreteEnvironment> Clone() const override {
    return std::make_unique<DynamicBlockStacking>(*this);
  }
  std::string StateLabel(int state) const override { return blocks_.StateLabel(state); }
  std::string ActionLabel(int action) const override;

 private:
  BlockStacking blocks_;
  std::vector<std::pair<int, int>> swaps_;  // change m = index + 1
};

}  // namespace sera::models
