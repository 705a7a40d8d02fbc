#pragma once
// FNV-1a, 64 bit: a fast checksum that detects torn or edited files
// (checkpoints, run folders). Not a cryptographic hash: it guards against
// accidents and hand edits, not against an adversary who recomputes it.
//
//   const std::uint64_t sum = sera::solvers::Fnv1a64(bytes);

#include <cstdint>
#include <string_view>

namespace sera::solvers {

inline std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

}  // namespace sera::solvers
