// libFuzzer harness: the YAML configuration loader. Any bytes must give a
// config or std::invalid_argument, never a crash, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sera/toolbox/config/simulation_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sera::toolbox::SimulationConfig config = sera::toolbox::ParseSimulationConfig(text, "fuzz.yaml");
    (void)sera::toolbox::ValidateSimulationConfig(config);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
