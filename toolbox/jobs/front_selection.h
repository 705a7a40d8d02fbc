#pragma once
// Choosing a front row by specification (`sera select`): requirements on
// pareto.csv columns ("overshoot1_deg<=5"), then the least value of one column
// or the knee of the objectives among the rows that meet them all. Rows that
// diverged never qualify. When none qualifies, the nearest row is the one
// with the least summed relative shortfall, sum_r max(0, miss_r / |bound_r|).
//
//   FrontSelection s = SelectFrontRow(front, {ParseRequirement("max_position_deviation_m<=0.1")},
//                                     "tracking", {});
//   if (s.row >= 0) gains = front.Gains(n).col(s.row);

#include <optional>
#include <string>
#include <vector>

#include "sera/toolbox/io/front_table.h"

namespace sera::toolbox {

struct Requirement {
  std::string column;
  std::string op;  ///< "<=", ">=", "<", ">"
  double bound = 0.0;
  std::string text;  ///< as given
};

/// "column<=value" (or >=, <, >); throws std::invalid_argument naming the text.
Requirement ParseRequirement(const std::string& text);

struct RequirementMiss {
  Requirement requirement;
  std::optional<double> value;  ///< empty: the row has no value there
};

struct FrontSelection {
  int row = -1;  ///< -1: no row meets every requirement
  std::vector<int> qualifying_rows;
  int nearest_row = -1;  ///< when row < 0: the row closest to meeting them
  std::vector<RequirementMiss> nearest_misses;
  /// Flying rows passed over because an objective (or the minimised column)
  /// is not a finite number.
  int unrankable_rows = 0;
};

/// Throws std::invalid_argument naming a requirement's or minimise's unknown
/// column (and listing the table's columns). With minimise empty the knee of
/// knee_columns (at least two) among the qualifying rows is chosen.
FrontSelection SelectFrontRow(const FrontTable& front, const std::vector<Requirement>& requirements,
                              const std::string& minimise, const std::vector<std::string>& knee_columns);

}  // namespace sera::toolbox
