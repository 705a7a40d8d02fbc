// libFuzzer harness: the checkpoint reader (header, fingerprint JSON, the
// NSGA-II state). Besides the bytes as given (which the state's checksum
// mostly rejects early), the same bytes with the checksum recomputed
// (FNV-1a 64, as Nsga2State::Serialize writes it) reach the state parser.
// Any input: a checkpoint or std::invalid_argument.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "sera/toolbox/io/checkpoint.h"

namespace {

std::uint64_t Fnv1a(const char* data, std::size_t size) {
  std::uint64_t hash = 14695981039346656037ull;
  for (std::size_t k = 0; k < size; ++k) {
    hash ^= static_cast<unsigned char>(data[k]);
    hash *= 1099511628211ull;
  }
  return hash;
}

void Parse(const std::string& bytes) {
  try {
    (void)sera::toolbox::ParseNsga2Checkpoint(bytes);
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  Parse(bytes);
  // Fix the trailing checksum of the state that follows the fingerprint.
  const std::size_t state = bytes.find("SERA-NSG");
  if (state != std::string::npos && bytes.size() >= state + 8 + 8) {
    const std::size_t body = bytes.size() - 8;
    const std::uint64_t checksum = Fnv1a(bytes.data() + state, body - state);
    std::memcpy(bytes.data() + body, &checksum, sizeof checksum);
    Parse(bytes);
  }
  return 0;
}
