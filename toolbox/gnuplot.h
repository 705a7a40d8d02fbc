#pragma once
// Plots through gnuplot (Debian gnuplot-nox, pngcairo terminal). A missing
// gnuplot is never an error for a run: callers say so and skip the picture.
//
//   std::string why;
//   if (!RunGnuplot(script, out / "front.png", &why)) std::cout << "plot skipped: " << why << "\n";

#include <filesystem>
#include <string>

namespace sera::toolbox {

/// Whether `gnuplot` can be run (looked up once on PATH).
bool GnuplotAvailable();

/// Runs gnuplot on `script` (written next to `png` as <png stem>.gp); returns
/// false with the reason in *why when gnuplot is missing or fails.
bool RunGnuplot(const std::string& script, const std::filesystem::path& png, std::string* why);

}  // namespace sera::toolbox
