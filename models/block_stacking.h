#pragma once
// Block stacking of seed §4.6.1 (Figure 4.1) and, with other data, the
// dynamic variant of §3.6.1: blocks wait at fixed pick positions and the
// robot picks one and places it on the target stack.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sera/models/discrete_environment.h"

namespace sera::models {

// A stacking rule; breaking one makes the stack fall (a failure).
struct BlockRule {
  enum class Kind {
    kMustBeBottom,      // `block` must be the bottom block of the stack
    kMustBeDirectlyOn,  // `block` may only be placed directly on `other`
    kNeverDirectlyOn,   // `block` must never be placed directly on `other`
  };
  Kind kind = Kind::kMustBeBottom;
  int block = 0;   // 0 = A, 1 = B, ...
  int other = -1;  // unused by kMustBeBottom
};

// The reward of one complete stack, bottom block first.
struct OrderReward {
  std::vector<int> order;
  double reward = 0.0;
};

// Everything that makes one block-stacking task: the rules and the rewards
// are data so that ch. 3's variant reuses the environment.
struct BlockStackingConfig {
  int num_blocks = 4;  // 2..kMaxBlocks
  std::vector<BlockRule> rules;
  // Complete stacks with a reward; the highest-valued ones are the goal.
  std::vector<OrderReward> order_rewards;
  double other_order_reward = 0.0;  // complete stacks not listed above
  double failure_reward = -1.0;
  double step_reward = 0.0;

  static constexpr int kMaxBlocks = 6;

  // Seed §4.6.1: A at the bottom, D directly on C, D never on B; A-B-C-D is
  // the goal (+1), a failure -1, anything else 0.
  static BlockStackingConfig Chapter4();
  // Seed §3.6.1: only "A at the bottom"; A-B-C-D 1, A-B-D-C 0.8, A-C-B-D 0.6,
  // A-D-C-B 0.4, other orders and moves 0, a failure -1.
  static BlockStackingConfig Chapter3();

  // False with a reason when a field is out of range (block ids outside
  // 0..num_blocks-1, an order that is not a permutation, non-finite rewards).
  bool IsValid(std::string* why) const;
};

// The block-stacking environment. State: the blocks stacked on the target so
// far, bottom first (the empty stack is the start). Action i: pick the block
// waiting at pick position i and place it on top of the stack; positions
// whose block is already stacked are not available (Step() rejects them with
// std::invalid_argument). A placement that breaks a rule is a failure: reward
// failure_reward, the placed block falls and goes back to its position, the
// blocks below stay (so that a recovery starts from a known stack; the seed's
// second assumption of §4.5.1 covers re-stacking). A complete stack ends the
// episode with its order's reward; the best order is the goal.
//
// Blocks start at positions A@0, B@1, ...; SwapPickPositions() models ch. 3's
// environment changes (the caller draws them; this class has no randomness).
//
//   models::BlockStacking blocks(models::BlockStackingConfig::Chapter4());
//   blocks.Reset();
//   blocks.Step(0);                                   // A on the target, reward 0
//   models::StepResult r = blocks.Step(3);            // D on A breaks "D on C"
//   // r.failure, r.reward == -1, blocks.state() is still "A"
class BlockStacking final : public DiscreteEnvironment {
 public:
  explicit BlockStacking(const BlockStackingConfig& config);

  const BlockStackingConfig& config() const { return config_; }
  int num_blocks() const { return config_.num_blocks; }
  // The stack of `state`, bottom first.
  const std::vector<int>& Stack(int state) const { return stacks_[static_cast<std::size_t>(state)]; }
  // The state whose stack is `order` (bottom first); -1 if there is none.
  int StateOf(const std::vector<int>& order) const;
  // Which block waits at pick position i.
  int BlockAt(int position) const { return positions_[static_cast<std::size_t>(position)]; }
  void SwapPickPositions(int i, int j);
  // True if placing `block` on the stack of `state` breaks a rule.
  bool BreaksRule(int state, int block) const;

  // DiscreteEnvironment
  std::string name() const override { return "blocks"; }
  int num_states() const override { return static_cast<int>(stacks_.size()); }
  int num_actions() const override { return config_.num_blocks; }
  int start_state() const override { return 0; }
  int state() const override { return state_; }
  ActionMask available_actions(int state) const override;
  double failure_reward() const override { return config_.failure_reward; }
  StepResult Step(int action) override;
  void Reset() override { state_ = 0; }
  bool StepBack(const SafeStep& step) override;
  StepResult Simulate(int state, int action) const override;
  std::unique_ptr<DiscreteEnvironment> Clone() const override {
    return std::make_unique<BlockStacking>(*this);
  }
  std::string StateLabel(int state) const override;
  std::string ActionLabel(int action) const override;

 private:
  // Placing `block` on stack `state`.
  StepResult Place(int state, int block) const;

  BlockStackingConfig config_;
  std::vector<std::vector<int>> stacks_;   // state -> stack, bottom first
  std::vector<std::uint32_t> stacked_;     // state -> bit set of stacked blocks
  std::vector<StepResult> placements_;     // state * num_blocks + block
  std::vector<int> positions_;             // pick position -> block
  int state_ = 0;
};

// "A-B-C" for the stack {0, 1, 2}; "empty" for no block.
std::string BlockOrderLabel(const std::vector<int>& order);

}  // namespace sera::models
