// Measured brightness ratios of candidate targets: the layout of thesis
// tables 4.1 / 4.2 (rows = measurement conditions, columns = candidates).
#pragma once

#include <string>
#include <vector>

namespace poscom {

/// One camera's table of ratio averages.
struct RatioTable {
  /// Camera the table was measured with (names the rows in reports).
  std::string camera;
  /// Candidate target ids, one per column (header "t<id>" or "<id>").
  std::vector<int> candidate_ids;
  /// Condition labels, one per row (first column).
  std::vector<std::string> conditions;
  /// values[row][column]; NaN where a cell was left empty.
  std::vector<std::vector<double>> values;
};

/// Parse CSV text: lines starting with '#' are comments, the first other
/// line is the header "condition,t1,t2,...". Throws poscom::Error
/// "<source>: line N: <problem>" on a malformed cell or a ragged row.
RatioTable parse_ratio_table(const std::string &text, const std::string &source,
                             const std::string &camera);
/// Load a table file; errors name the file.
RatioTable load_ratio_table(const std::string &path, const std::string &camera);

} // namespace poscom

namespace poscom {

/// A published range of one target (thesis table 4.3: overall min / max /
/// average over both cameras).
struct ReferenceRange {
  int id = 0;
  double min = 0, max = 0, mean = 0;
};

/// Read columns `target`, `overall_min`, `overall_max`, `overall_avg` of a
/// table-4.3 style CSV ('#' comments). Throws poscom::Error naming the file,
/// line and column.
std::vector<ReferenceRange> load_reference_ranges(const std::string &path);

} // namespace poscom
