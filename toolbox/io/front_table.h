#pragma once
// Reading a CSV table back (a `sera tune` pareto.csv or any gains CSV): the
// header, the cells of every row, columns by name. Used by `sera select`,
// `sera simulate --run` and the warm start of `sera tune`.
//
//   FrontTable front = ReadFrontTable("runs/tune-1/pareto.csv");
//   double v = front.Number(0, "goal_tracking");

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sera::toolbox {

struct FrontTable {
  std::string path;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  int num_rows() const { return static_cast<int>(rows.size()); }
  /// Index of a column, -1 when absent.
  int Column(const std::string& name) const;
  /// The number in row `row`, column `name`; empty for an empty cell.
  /// Throws std::invalid_argument for an unknown column or a cell that is not a number.
  std::optional<double> Number(int row, const std::string& name) const;
  /// The cell text; throws for an unknown column.
  const std::string& Cell(int row, const std::string& name) const;
  /// The 3 (6 + n) gains of every row as columns (n x rows); throws naming a missing gain column.
  Eigen::MatrixXd Gains(int num_links) const;
};

/// Throws std::invalid_argument when the file cannot be read or has no header.
FrontTable ReadFrontTable(const std::string& path);

}  // namespace sera::toolbox
