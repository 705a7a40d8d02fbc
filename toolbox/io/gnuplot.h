#pragma once
// Plots through gnuplot (Debian gnuplot-nox, pngcairo terminal). A missing
// gnuplot is never an error for a run: callers say so and skip the picture.
//
// No user text (a path, a gain-set or environment name, a title) is ever
// pasted into a script as code: text goes through GnuplotString, which turns
// any bytes into a gnuplot string expression that evaluates to exactly those
// bytes, and gnuplot runs without a shell. A file name is more than text to
// gnuplot: one that begins with '|' (set output, set print, set table) or
// '<' (plot) is a command it hands to a shell. So every file name goes
// through GnuplotPath, which makes it absolute: it then begins with '/'.
//
//   script << "set output " << GnuplotPath(out / "front.png") << "\n"
//          << "plot " << GnuplotPath(data) << " using 1:2 title " << GnuplotString(name) << "\n";
//   std::string why;
//   if (!RunGnuplot(script.str(), out / "front.png", &why)) std::cout << "plot skipped: " << why << "\n";

#include <sys/types.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <string_view>

namespace sera::toolbox {

/// A gnuplot string expression whose value is exactly `text`, safe to place
/// wherever gnuplot takes a string (set output, plot file names, title,
/// set title/xlabel/label): printable runs go into single quotes (where
/// gnuplot expands neither backquotes, `@` macros nor backslashes), a single
/// quote into "'", control characters and newlines into "\ooo" octal
/// escapes, joined by the `.` concatenation operator inside parentheses.
///
///   GnuplotString("bob's run")  ==  "('bob'.\"'\".'s run')"
///   GnuplotString("a\nb")       ==  "('a'.\"\\012\".'b')"
std::string GnuplotString(std::string_view text);

/// A gnuplot string expression for the file `path`, never readable as a
/// command: the path is made absolute and lexically normal, so its value
/// begins with '/', never with '|' or '<' (whatever the user's --out was:
/// "|touch X" becomes "/cwd/|touch X", a file name).
///
///   GnuplotPath("|x/a.png")  ==  "'/<cwd>/|x/a.png'"
std::string GnuplotPath(const std::filesystem::path& path);

/// `text` made safe as one whitespace-free-quoted label field of a data file
/// or inline data block read with `using ...:n` (e.g. "\"set 4\""): double
/// quotes, backslashes and control characters become '_' (data, never code;
/// the label would otherwise end a field or a line early).
std::string GnuplotDataLabel(std::string_view text);

/// Whether an executable `gnuplot` is on PATH (looked up once, not started).
bool GnuplotAvailable();

/// Runs gnuplot on `script` (written next to `png` as <png stem>.gp) without a
/// shell; returns false with the reason in *why when gnuplot is missing or
/// fails, the reason then holding gnuplot's exit status and the end of its
/// error output. Warnings that gnuplot prints while it succeeds are returned
/// in *why too (empty when it said nothing).
bool RunGnuplot(const std::string& script, const std::filesystem::path& png, std::string* why);

/// One gnuplot process started ahead of the plots it will draw, so that its
/// start (the program, its libraries, cairo's fonts: about 0.04 s of a cold
/// gnuplot's 0.14 s on responses.png) overlaps the work before them instead
/// of adding to the end of a run. It reads its commands from a socket and
/// runs in a process group of its own (a Ctrl-C at the terminal reaches sera,
/// which still draws its plots, not gnuplot).
///
/// Draw is RunGnuplot through this process, with the same pictures byte for
/// byte: the script is written next to png as <stem>.gp, then gnuplot gets
/// `reset session` (its defaults, as a gnuplot of its own starts from) and
/// `load` of that file (GnuplotPath: never a command), and the output is
/// closed. A failing command fails the draw with gnuplot's error output, and
/// the process goes on to the next. Without gnuplot, or once the process
/// has ended, Draw runs RunGnuplot. Thread-safe: draws take turns.
///
///   GnuplotSession gnuplot;  // starts now
///   ...                      // the work before the plots
///   gnuplot.Draw(script, out / "front.png", &why);
class GnuplotSession {
 public:
  GnuplotSession();
  ~GnuplotSession();  ///< ends gnuplot's input and waits for it
  GnuplotSession(const GnuplotSession&) = delete;
  GnuplotSession& operator=(const GnuplotSession&) = delete;

  bool Draw(const std::string& script, const std::filesystem::path& png, std::string* why);
  /// Whether the process is up (false without gnuplot, or once it ended).
  bool running() const;

 private:
  std::string Done();  // the commands that end a draw: output closed, then this draw's marker line
  bool Send(const std::string& commands);
  bool Await(long answer, std::string* output, long* errors);  // false: the process ended first
  bool Answer(const std::string& commands, std::string* output, long* errors);
  void End();

  mutable std::mutex mutex_;
  pid_t pid_ = -1;
  int in_ = -1, err_ = -1;  // gnuplot's stdin (a socket) and stderr (a pipe)
  std::string marker_, unread_;
  long sent_ = 0, awaited_ = 0;  // answers asked for, and read
};

}  // namespace sera::toolbox
