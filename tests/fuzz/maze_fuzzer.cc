// libFuzzer harness: the maze text parser. Any bytes: a maze or
// std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "sera/models/maze.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    sera::models::MazeRules rules;
    rules.boundary_is_failure = size % 2 == 0;
    (void)sera::models::Maze::Parse(text, "fuzz.txt", rules);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
