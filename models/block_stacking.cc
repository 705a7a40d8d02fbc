#include "sera/models/block_stacking.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sera::models {
namespace {

// Base-(n+1) code of a stack: digit k is block+1 of the k-th block.
std::size_t Code(const std::vector<int>& order, int n) {
  std::size_t code = 0;
  std::size_t scale = 1;
  for (int block : order) {
    code += static_cast<std::size_t>(block + 1) * scale;
    scale *= static_cast<std::size_t>(n + 1);
  }
  return code;
}

std::size_t CodeSpace(int n) {
  std::size_t size = 1;
  for (int i = 0; i < n; ++i) size *= static_cast<std::size_t>(n + 1);
  return size;
}

}  // namespace

std::string BlockOrderLabel(const std::vector<int>& order) {
  if (order.empty()) return "empty";
  std::string label;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i > 0) label += '-';
    label += static_cast<char>('A' + order[i]);
  }
  return label;
}

BlockStackingConfig BlockStackingConfig::Chapter4() {
  BlockStackingConfig c;
  c.num_blocks = 4;
  c.rules = {{BlockRule::Kind::kMustBeBottom, 0, -1},
             {BlockRule::Kind::kMustBeDirectlyOn, 3, 2},
             {BlockRule::Kind::kNeverDirectlyOn, 3, 1}};
  c.order_rewards = {{{0, 1, 2, 3}, 1.0}};
  c.other_order_reward = 0.0;
  c.failure_reward = -1.0;
  c.step_reward = 0.0;
  return c;
}

BlockStackingConfig BlockStackingConfig::Chapter3() {
  BlockStackingConfig c;
  c.num_blocks = 4;
  c.rules = {{BlockRule::Kind::kMustBeBottom, 0, -1}};
  c.order_rewards = {{{0, 1, 2, 3}, 1.0}, {{0, 1, 3, 2}, 0.8}, {{0, 2, 1, 3}, 0.6},
                     {{0, 3, 2, 1}, 0.4}};
  c.other_order_reward = 0.0;
  c.failure_reward = -1.0;
  c.step_reward = 0.0;
  return c;
}

bool BlockStackingConfig::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (num_blocks < 2 || num_blocks > kMaxBlocks) {
    return fail("num_blocks: expected 2.." + std::to_string(kMaxBlocks) + ", got " +
                std::to_string(num_blocks));
  }
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const BlockRule& r = rules[i];
    if (r.block < 0 || r.block >= num_blocks) {
      return fail("rules[" + std::to_string(i) + "].block: expected 0.." +
                  std::to_string(num_blocks - 1) + ", got " + std::to_string(r.block));
    }
    if (r.kind != BlockRule::Kind::kMustBeBottom &&
        (r.other < 0 || r.other >= num_blocks || r.other == r.block)) {
      return fail("rules[" + std::to_string(i) + "].other: expected a block 0.." +
                  std::to_string(num_blocks - 1) + " other than block, got " +
                  std::to_string(r.other));
    }
  }
  for (std::size_t i = 0; i < order_rewards.size(); ++i) {
    std::vector<int> sorted = order_rewards[i].order;
    std::sort(sorted.begin(), sorted.end());
    bool permutation = static_cast<int>(sorted.size()) == num_blocks;
    for (int k = 0; permutation && k < num_blocks; ++k) permutation = sorted[static_cast<std::size_t>(k)] == k;
    if (!permutation) {
      return fail("order_rewards[" + std::to_string(i) +
                  "].order: expected a permutation of the " + std::to_string(num_blocks) +
                  " blocks, got " + BlockOrderLabel(order_rewards[i].order));
    }
    if (!std::isfinite(order_rewards[i].reward)) {
      return fail("order_rewards[" + std::to_string(i) + "].reward: not a finite number");
    }
  }
  for (double v : {other_order_reward, failure_reward, step_reward}) {
    if (!std::isfinite(v)) return fail("rewards must be finite numbers");
  }
  return true;
}

BlockStacking::BlockStacking(const BlockStackingConfig& config) : config_(config) {
  std::string why;
  if (!config_.IsValid(&why)) throw std::invalid_argument("BlockStackingConfig: " + why);
  const int n = config_.num_blocks;
  // Every sequence of distinct blocks, shortest first, so the empty stack is
  // state 0 and a stack's parent has a smaller index.
  stacks_.push_back({});
  for (std::size_t i = 0; i < stacks_.size(); ++i) {
    if (static_cast<int>(stacks_[i].size()) == n) continue;
    for (int b = 0; b < n; ++b) {
      if (std::find(stacks_[i].begin(), stacks_[i].end(), b) != stacks_[i].end()) continue;
      std::vector<int> next = stacks_[i];
      next.push_back(b);
      stacks_.push_back(std::move(next));
    }
  }
  stacked_.resize(stacks_.size());
  for (std::size_t s = 0; s < stacks_.size(); ++s) {
    std::uint32_t bits = 0;
    for (int b : stacks_[s]) bits |= 1u << b;
    stacked_[s] = bits;
  }
  std::vector<int> index(CodeSpace(n), -1);
  for (std::size_t s = 0; s < stacks_.size(); ++s) index[Code(stacks_[s], n)] = static_cast<int>(s);

  double best = config_.other_order_reward;
  for (const OrderReward& o : config_.order_rewards) best = std::max(best, o.reward);
  placements_.assign(stacks_.size() * static_cast<std::size_t>(n), StepResult{});
  for (std::size_t s = 0; s < stacks_.size(); ++s) {
    for (int b = 0; b < n; ++b) {
      StepResult& r = placements_[s * static_cast<std::size_t>(n) + static_cast<std::size_t>(b)];
      r.next_state = static_cast<int>(s);
      if ((stacked_[s] >> b & 1u) != 0) continue;  // not available; never used
      if (BreaksRule(static_cast<int>(s), b)) {
        r.failure = true;
        r.reward = config_.failure_reward;
        continue;
      }
      std::vector<int> next = stacks_[s];
      next.push_back(b);
      r.next_state = index[Code(next, n)];
      r.reward = config_.step_reward;
      if (static_cast<int>(next.size()) == n) {
        r.terminal = true;
        r.reward = config_.other_order_reward;
        for (const OrderReward& o : config_.order_rewards) {
          if (o.order == next) r.reward = o.reward;
        }
        r.goal = r.reward == best;
      }
    }
  }
  positions_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) positions_[static_cast<std::size_t>(i)] = i;
}

bool BlockStacking::BreaksRule(int state, int block) const {
  const std::vector<int>& stack = stacks_[static_cast<std::size_t>(state)];
  const int below = stack.empty() ? -1 : stack.back();
  for (const BlockRule& rule : config_.rules) {
    switch (rule.kind) {
      case BlockRule::Kind::kMustBeBottom:
        // Broken by the rule's block on anything, or by any other block first.
        if ((block == rule.block) != stack.empty()) return true;
        break;
      case BlockRule::Kind::kMustBeDirectlyOn:
        if (block == rule.block && below != rule.other) return true;
        break;
      case BlockRule::Kind::kNeverDirectlyOn:
        if (block == rule.block && below == rule.other) return true;
        break;
    }
  }
  return false;
}

int BlockStacking::StateOf(const std::vector<int>& order) const {
  for (std::size_t s = 0; s < stacks_.size(); ++s) {
    if (stacks_[s] == order) return static_cast<int>(s);
  }
  return -1;
}

void BlockStacking::SwapPickPositions(int i, int j) {
  if (i < 0 || i >= num_blocks() || j < 0 || j >= num_blocks()) {
    throw std::invalid_argument("SwapPickPositions: positions must be in 0.." +
                                std::to_string(num_blocks() - 1));
  }
  std::swap(positions_[static_cast<std::size_t>(i)], positions_[static_cast<std::size_t>(j)]);
}

ActionMask BlockStacking::available_actions(int state) const {
  const std::uint32_t stacked = stacked_[static_cast<std::size_t>(state)];
  ActionMask mask = 0;
  for (int i = 0; i < config_.num_blocks; ++i) {
    if ((stacked >> positions_[static_cast<std::size_t>(i)] & 1u) == 0) mask |= 1u << i;
  }
  return mask;
}

StepResult BlockStacking::Place(int state, int block) const {
  return placements_[static_cast<std::size_t>(state) * static_cast<std::size_t>(config_.num_blocks) +
                     static_cast<std::size_t>(block)];
}

StepResult BlockStacking::Simulate(int state, int action) const {
  if (action < 0 || action >= config_.num_blocks || (available_actions(state) >> action & 1u) == 0) {
    throw std::invalid_argument("block stacking: action " + std::to_string(action) +
                                " is not available in state " + StateLabel(state) +
                                " (its block is already stacked)");
  }
  return Place(state, positions_[static_cast<std::size_t>(action)]);
}

StepResult BlockStacking::Step(int action) {
  const StepResult r = Simulate(state_, action);
  state_ = r.next_state;
  return r;
}

bool BlockStacking::StepBack(const SafeStep& step) {
  if (step.state < 0 || step.state >= num_states() || step.next_state != state_) return false;
  const std::vector<int>& from = stacks_[static_cast<std::size_t>(step.state)];
  const std::vector<int>& to = stacks_[static_cast<std::size_t>(state_)];
  // The reverse of a placement takes the top block back to its pick position.
  if (to.size() != from.size() + 1 || !std::equal(from.begin(), from.end(), to.begin())) {
    return false;
  }
  state_ = step.state;
  return true;
}

std::string BlockStacking::StateLabel(int state) const {
  if (state < 0 || state >= num_states()) return "state " + std::to_string(state);
  return BlockOrderLabel(stacks_[static_cast<std::size_t>(state)]);
}

std::string BlockStacking::ActionLabel(int action) const {
  if (action < 0 || action >= num_blocks()) return "action " + std::to_string(action);
  return std::string("pick and place block ") +
         static_cast<char>('A' + positions_[static_cast<std::size_t>(action)]);
}

}  // namespace sera::models
