#include "poscom/detect/change_watch.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace poscom {

ChangeWatch::ChangeWatch(ChangeWatchOptions options) : options_(options) {
  if (options_.sample_step_px < 1 ||
      options_.cell_px < options_.sample_step_px ||
      options_.cell_px % options_.sample_step_px != 0)
    throw Error("change watch: cell_px: must be a multiple of sample_step_px");
  if (!(options_.threshold > 0))
    throw Error("change watch: threshold: must be > 0");
}

void ChangeWatch::reset() {
  previous_.release();
  type_ = -1;
}

cv::Mat ChangeWatch::update(const cv::Mat &image) {
  const int s = options_.sample_step_px;
  const int cols = (image.cols + s - 1) / s, rows = (image.rows + s - 1) / s;
  // Two sample buffers, swapped: no allocation per frame (page faults cost
  // more than the comparison on a virtual machine).
  const bool comparable =
      type_ == image.type() && size_ == image.size() && !previous_.empty();
  current_.create(rows, cols, CV_32FC1);
  const bool is16 = image.depth() == CV_16U;
  const float scale = is16 ? 1.0f / 65535 : 1.0f / 255;
  const size_t ps = image.elemSize();
  for (int j = 0; j < rows; ++j) {
    const uchar *row = image.ptr(j * s);
    float *out = current_.ptr<float>(j);
    if (is16)
      for (int i = 0; i < cols; ++i)
        out[i] = scale * *reinterpret_cast<const uint16_t *>(row + i * s * ps);
    else
      for (int i = 0; i < cols; ++i)
        out[i] = scale * row[i * s * ps];
  }
  cv::Mat cells;
  if (comparable) {
    const int k = options_.cell_px / s;
    const int ccols = (cols + k - 1) / k, crows = (rows + k - 1) / k;
    cells = cv::Mat::zeros(crows, ccols, CV_8UC1);
    std::vector<float> sum(ccols);
    for (int cj = 0; cj < crows; ++cj) {
      std::fill(sum.begin(), sum.end(), 0.0f);
      const int j1 = std::min(rows, (cj + 1) * k);
      for (int j = cj * k; j < j1; ++j) {
        const float *a = current_.ptr<float>(j), *b = previous_.ptr<float>(j);
        for (int ci = 0, i = 0; ci < ccols; ++ci) {
          float d = 0;
          for (const int i1 = std::min(cols, i + k); i < i1; ++i)
            d += std::abs(a[i] - b[i]);
          sum[ci] += d;
        }
      }
      const int n_rows = j1 - cj * k;
      for (int ci = 0; ci < ccols; ++ci) {
        const int n = n_rows * (std::min(cols, (ci + 1) * k) - ci * k);
        cells.at<uchar>(cj, ci) = sum[ci] > options_.threshold * n;
      }
    }
  }
  std::swap(previous_, current_);
  type_ = image.type();
  size_ = image.size();
  return cells;
}

std::vector<cv::Rect> changed_regions(cv::Mat cells, int cell_px,
                                      const std::vector<cv::Rect> &explained,
                                      const cv::Size &frame) {
  std::vector<cv::Rect> out;
  if (cells.empty())
    return out;
  for (const cv::Rect &r : explained) {
    if (r.empty())
      continue;
    const int c0 = std::max(0, r.x / cell_px), r0 = std::max(0, r.y / cell_px);
    const int c1 = std::min(cells.cols - 1, (r.x + r.width - 1) / cell_px),
              r1 = std::min(cells.rows - 1, (r.y + r.height - 1) / cell_px);
    for (int j = r0; j <= r1; ++j)
      for (int i = c0; i <= c1; ++i)
        cells.at<uchar>(j, i) = 0;
  }
  // Groups by flood fill on the small grid (40 x 32 cells for 1280x1024).
  std::vector<cv::Point> stack;
  for (int j = 0; j < cells.rows; ++j)
    for (int i = 0; i < cells.cols; ++i) {
      if (cells.at<uchar>(j, i) != 1)
        continue;
      int x0 = i, y0 = j, x1 = i, y1 = j;
      stack.assign(1, {i, j});
      cells.at<uchar>(j, i) = 2;
      while (!stack.empty()) {
        const cv::Point p = stack.back();
        stack.pop_back();
        x0 = std::min(x0, p.x);
        y0 = std::min(y0, p.y);
        x1 = std::max(x1, p.x);
        y1 = std::max(y1, p.y);
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int u = p.x + dx, v = p.y + dy;
            if (u >= 0 && v >= 0 && u < cells.cols && v < cells.rows &&
                cells.at<uchar>(v, u) == 1) {
              cells.at<uchar>(v, u) = 2;
              stack.push_back({u, v});
            }
          }
      }
      out.push_back(cv::Rect(x0 * cell_px, y0 * cell_px,
                             (x1 - x0 + 1) * cell_px, (y1 - y0 + 1) * cell_px) &
                    cv::Rect(0, 0, frame.width, frame.height));
    }
  return out;
}

} // namespace poscom
