#include "toolbox/gnuplot.h"

#include <cstdlib>

#include "toolbox/atomic_file.h"

namespace sera::toolbox {

bool GnuplotAvailable() {
  static const bool available = std::system("gnuplot --version > /dev/null 2>&1") == 0;
  return available;
}

bool RunGnuplot(const std::string& script, const std::filesystem::path& png, std::string* why) {
  if (!GnuplotAvailable()) {
    if (why != nullptr) *why = "gnuplot is not installed (apt-get install gnuplot-nox)";
    return false;
  }
  std::filesystem::path gp = png;
  gp.replace_extension(".gp");
  ReplaceFileAtomically(gp, script);
  // The path is ours (an --out folder); quote it for the shell.
  std::string quoted = "'";
  for (char c : gp.string()) {
    if (c == '\'') {
      quoted += "'\\''";
    } else {
      quoted += c;
    }
  }
  quoted += "'";
  const int rc = std::system(("gnuplot " + quoted + " > /dev/null 2>&1").c_str());
  if (rc != 0) {
    if (why != nullptr) *why = "gnuplot failed on " + gp.string();
    return false;
  }
  return true;
}

}  // namespace sera::toolbox
