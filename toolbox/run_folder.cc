#include "toolbox/run_folder.h"

#include <ctime>

namespace sera::toolbox {

std::string Timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y%m%d-%H%M%S", &local);
  return buffer;
}

std::filesystem::path OutputFolder(const std::string& out, const std::string& prefix) {
  return out.empty() ? std::filesystem::path("runs") / (prefix + "-" + Timestamp()) : std::filesystem::path(out);
}

}  // namespace sera::toolbox
