#include "sera/models/dynamic_block_stacking.h"

#include <algorithm>
#include <stdexcept>

namespace sera::models {

DynamicBlockStacking::DynamicBlockStacking(const BlockStackingConfig& config) : blocks_(config) {
  const int n = blocks_.num_blocks();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) swaps_.emplace_back(i, j);
  }
}

std::pair<int, int> DynamicBlockStacking::swapped_positions(int m) const {
  if (m < 1 || m > num_changes()) {
    throw std::invalid_argument("change m: expected 1.." + std::to_string(num_changes()) +
                                ", got " + std::to_string(m));
  }
  return swaps_[static_cast<std::size_t>(m - 1)];
}

void DynamicBlockStacking::ApplyChange(int m) {
  const auto [i, j] = swapped_positions(m);
  blocks_.SwapPickPositions(i, j);
}

std::string DynamicBlockStacking::ChangeLabel(int m) const {
  const auto [i, j] = swapped_positions(m);
  return "swap positions " + std::to_string(i + 1) + " and " + std::to_string(j + 1);
}

std::vector<int> DynamicBlockStacking::environment_state() const {
  std::vector<int> state(static_cast<std::size_t>(blocks_.num_blocks()));
  for (int i = 0; i < blocks_.num_blocks(); ++i) state[static_cast<std::size_t>(i)] = blocks_.BlockAt(i);
  return state;
}

void DynamicBlockStacking::SetEnvironmentState(const std::vector<int>& state) {
  const int n = blocks_.num_blocks();
  std::vector<int> sorted = state;
  std::sort(sorted.begin(), sorted.end());
  bool permutation = static_cast<int>(state.size()) == n;
  for (int k = 0; permutation && k < n; ++k) permutation = sorted[static_cast<std::size_t>(k)] == k;
  if (!permutation) {
    throw std::invalid_argument("dynamic blocks: environment state must give each of the " +
                                std::to_string(n) + " positions a different block 0.." +
                                std::to_string(n - 1));
  }
  // Selection by swaps: position i receives its block from wherever it is.
  for (int i = 0; i < n; ++i) {
    if (blocks_.BlockAt(i) == state[static_cast<std::size_t>(i)]) continue;
    for (int j = i + 1; j < n; ++j) {
      if (blocks_.BlockAt(j) == state[static_cast<std::size_t>(i)]) {
        blocks_.SwapPickPositions(i, j);
        break;
      }
    }
  }
}

std::vector<double> DynamicBlockStacking::EnvironmentFeatures(const std::vector<int>& state) const {
  const int n = blocks_.num_blocks();
  if (static_cast<int>(state.size()) != n) {
    throw std::invalid_argument("dynamic blocks: environment state of size " +
                                std::to_string(state.size()) + ", expected " + std::to_string(n));
  }
  std::vector<double> features(static_cast<std::size_t>(n * n), 0.0);
  for (int i = 0; i < n; ++i) {
    const int block = state[static_cast<std::size_t>(i)];
    if (block < 0 || block >= n) {
      throw std::invalid_argument("dynamic blocks: block " + std::to_string(block) +
                                  " outside 0.." + std::to_string(n - 1));
    }
    features[static_cast<std::size_t>(i * n + block)] = 1.0;
  }
  return features;
}

std::string DynamicBlockStacking::ActionLabel(int action) const {
  if (action < 0 || action >= num_actions()) return "action " + std::to_string(action);
  return "pick from position " + std::to_string(action + 1);
}

}  // namespace sera::models
