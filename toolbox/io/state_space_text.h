#pragma once
// A sampled SISO loop as plain numbers, for MATLAB, Octave or NumPy:
//   T n            the sample time (s) and the state size
//   A              n rows of n numbers
//   B'             one row of n numbers
//   C              one row of n numbers
//   D              one number
// Space-separated, every number with 17 significant digits (exact for
// doubles). Octave: M = dlmread(file); T = M(1,1); n = M(1,2); ...
//
//   WriteStateSpaceText(loop, dir / "hover_mu_x.txt");   // atomically

#include <filesystem>
#include <string>

#include "sera/tuning/loop_margins.h"

namespace sera::toolbox {

std::string StateSpaceText(const tuning::DiscreteSiso& loop);
/// Writes StateSpaceText atomically; throws std::runtime_error naming the path.
void WriteStateSpaceText(const tuning::DiscreteSiso& loop, const std::filesystem::path& path);

}  // namespace sera::toolbox
