// Printer / paper response: which printed gray level gives which brightness
// ratio (stripe / white paper, linear intensity). Thesis 4.2: stripes printed
// at gray levels 0, 16, 32, ... on white (255); tables 4.1 / 4.2 give the
// ratios two cameras measured for them.
#pragma once

#include <string>
#include <vector>

namespace poscom {

/// A monotone, piecewise-linear response ratio(gray), gray in 0..255.
class PrinterResponse {
public:
  /// Points (gray, ratio) in any order. Made monotone by pool-adjacent-
  /// violators (ratios must not fall as gray rises), equal ratios merged,
  /// so that the inverse is a function. Throws poscom::Error("<source>: ...")
  /// on fewer than 2 points, gray outside 0..255 or ratio outside (0, 1].
  PrinterResponse(std::vector<double> gray, std::vector<double> ratio,
                  const std::string &source = "printer response");

  /// The thesis's: target k (1..14) printed at gray 16 (k - 1) (the text
  /// says "starting with 0 ... always increasing the gray level with 16";
  /// its other reading "0, 15, 31, ..." differs by one level), ratio = mean
  /// of tables 4.1 and 4.2 over both cameras and all 16 conditions (table
  /// 4.1 target 12 row 7 read as 0.657, not the printed 0.857), and white
  /// 255 -> 1.
  static PrinterResponse thesis_default();

  /// Ratio printed by a gray level (clamped to the measured span).
  double ratio_for_gray(double gray) const;
  /// Gray level that prints `ratio`. A ratio up to `slack` beyond the
  /// printable span [ratio(first), ratio(last)] is clamped to its end (the
  /// thesis catalog's 0.146 for target 1 is its black, measured 0.1461);
  /// farther out throws poscom::Error.
  double gray_for_ratio(double ratio, double slack = 0.005) const;

  double min_ratio() const { return ratio_.front(); }
  double max_ratio() const { return ratio_.back(); }
  const std::vector<double> &grays() const { return gray_; }
  const std::vector<double> &ratios() const { return ratio_; }
  /// Points the monotone fit changed (pooled or merged).
  int adjusted_points() const { return adjusted_; }

private:
  std::vector<double> gray_, ratio_;
  int adjusted_ = 0;
};

/// Load a measured response: CSV "gray,ratio" per line ('#' comments, an
/// optional header line). Errors name the file and line.
PrinterResponse load_printer_response(const std::string &path);

} // namespace poscom
