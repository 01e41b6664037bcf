#include "poscom/train/printer_response.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>

namespace poscom {

namespace {

// Pool adjacent violators on points sorted by gray: a block's ratio is the
// mean of its points, its gray the mean of theirs.
struct Block {
  double gray_sum = 0, ratio_sum = 0;
  int n = 0;
  double ratio() const { return ratio_sum / n; }
  double gray() const { return gray_sum / n; }
};

std::vector<Block> pool_violators(const std::vector<double> &g,
                                  const std::vector<double> &r) {
  std::vector<Block> blocks;
  for (size_t i = 0; i < g.size(); ++i) {
    blocks.push_back({g[i], r[i], 1});
    // Merge while the newest block does not rise above its predecessor;
    // equal ratios merge too, so the inverse stays a function.
    while (blocks.size() > 1 &&
           blocks[blocks.size() - 2].ratio() >= blocks.back().ratio()) {
      Block b = blocks.back();
      blocks.pop_back();
      blocks.back().gray_sum += b.gray_sum;
      blocks.back().ratio_sum += b.ratio_sum;
      blocks.back().n += b.n;
    }
  }
  return blocks;
}

double interpolate(const std::vector<double> &x, const std::vector<double> &y,
                   double v) {
  if (v <= x.front())
    return y.front();
  if (v >= x.back())
    return y.back();
  const size_t k = std::upper_bound(x.begin(), x.end(), v) - x.begin();
  const double t = (v - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

} // namespace

PrinterResponse::PrinterResponse(std::vector<double> gray,
                                 std::vector<double> ratio,
                                 const std::string &source) {
  if (gray.size() != ratio.size() || gray.size() < 2)
    throw Error(source + ": needs at least 2 (gray, ratio) points");
  for (size_t i = 0; i < gray.size(); ++i) {
    if (!(gray[i] >= 0 && gray[i] <= 255))
      throw Error(source + ": point " + std::to_string(i + 1) +
                  ": gray must be in 0..255");
    if (!(ratio[i] > 0 && ratio[i] <= 1))
      throw Error(source + ": point " + std::to_string(i + 1) +
                  ": ratio must be in (0, 1]");
  }
  std::vector<size_t> order(gray.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return gray[a] < gray[b]; });
  std::vector<double> g, r;
  for (size_t i : order)
    g.push_back(gray[i]), r.push_back(ratio[i]);
  const auto blocks = pool_violators(g, r);
  if (blocks.size() < 2)
    throw Error(source + ": ratio does not rise with gray level");
  for (const auto &b : blocks) {
    gray_.push_back(b.gray());
    ratio_.push_back(b.ratio());
    adjusted_ += b.n > 1 ? b.n : 0;
  }
}

PrinterResponse PrinterResponse::thesis_default() {
  // Means of tables 4.1 + 4.2 (32 readings per target, both cameras);
  // tests/train recomputes them from the CSVs.
  const double ratio[] = {0.1461, 0.1673, 0.1877, 0.2190, 0.2658,
                          0.3256, 0.3349, 0.3997, 0.4667, 0.5581,
                          0.5805, 0.6853, 0.7367, 0.8149};
  std::vector<double> g, r;
  for (int k = 1; k <= 14; ++k)
    g.push_back(16.0 * (k - 1)), r.push_back(ratio[k - 1]);
  g.push_back(255.0), r.push_back(1.0);
  return PrinterResponse(g, r, "thesis printer response");
}

double PrinterResponse::ratio_for_gray(double gray) const {
  return interpolate(gray_, ratio_, gray);
}

double PrinterResponse::gray_for_ratio(double ratio, double slack) const {
  if (!(ratio >= min_ratio() - slack && ratio <= max_ratio() + slack)) {
    std::ostringstream msg;
    msg << "ratio " << ratio << ": outside what the printer response gives ["
        << min_ratio() << ", " << max_ratio() << "]";
    throw Error(msg.str());
  }
  return interpolate(ratio_, gray_, ratio);
}

PrinterResponse load_printer_response(const std::string &path) {
  std::ifstream in(path);
  if (!in)
    throw Error(path + ": cannot open printer response");
  std::vector<double> g, r;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#')
      continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ss(line);
    double gray = 0, ratio = 0;
    if (!(ss >> gray >> ratio)) {
      if (g.empty() && line.find("gray") != std::string::npos)
        continue; // header
      throw Error(path + ": line " + std::to_string(line_no) +
                  ": expected \"gray,ratio\"");
    }
    g.push_back(gray), r.push_back(ratio);
  }
  return PrinterResponse(g, r, path);
}

} // namespace poscom
