#include "sera/toolbox/io/state_space_text.h"

#include <cstdio>

#include "sera/toolbox/io/atomic_file.h"

namespace sera::toolbox {
namespace {

void Append(std::string* out, double v, bool last) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  *out += buffer;
  *out += last ? '\n' : ' ';
}

}  // namespace

std::string StateSpaceText(const tuning::DiscreteSiso& loop) {
  const auto n = loop.a.rows();
  std::string out;
  Append(&out, loop.sample_time_s, false);
  Append(&out, static_cast<double>(n), true);
  for (Eigen::Index r = 0; r < n; ++r)
    for (Eigen::Index c = 0; c < n; ++c) Append(&out, loop.a(r, c), c + 1 == n);
  for (Eigen::Index c = 0; c < n; ++c) Append(&out, loop.b[c], c + 1 == n);
  for (Eigen::Index c = 0; c < n; ++c) Append(&out, loop.c[c], c + 1 == n);
  Append(&out, loop.d, true);
  return out;
}

void WriteStateSpaceText(const tuning::DiscreteSiso& loop, const std::filesystem::path& path) {
  ReplaceFileAtomically(path, StateSpaceText(loop));
}

}  // namespace sera::toolbox
