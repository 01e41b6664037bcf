#include "poscom/cell/residual_plot.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

const cv::Scalar kInk(40, 40, 40), kUsed(150, 150, 150), kFlagged(40, 40, 220);

// One panel: bars of value(i), clipped at 4x the rms so that an outlier
// does not flatten the rest (its bar gets an arrow head).
template <class F>
void panel(cv::Mat &img, const HandEyeResult &r, cv::Rect box,
           const char *title, double rms, F value) {
  const double top = std::max(4 * rms, 1e-9);
  cv::rectangle(img, box, kInk, 1);
  const int n = int(r.stations.size());
  const double w = double(box.width) / std::max(1, n);
  for (int i = 0; i < n; ++i) {
    const auto &s = r.stations[i];
    const double v = std::min(value(s), top);
    const int h = int(v / top * (box.height - 4));
    const cv::Point a(box.x + int(i * w + 0.2 * w), box.y + box.height - h);
    const cv::Point b(box.x + int((i + 1) * w - 0.2 * w),
                      box.y + box.height - 1);
    cv::rectangle(img, a, b, s.used ? kUsed : kFlagged, cv::FILLED);
    if (value(s) > top)
      cv::putText(img, "^", {a.x, box.y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                  kFlagged, 1);
    if (s.half_turn)
      cv::circle(img, {(a.x + b.x) / 2, b.y + 6}, 2, kInk, cv::FILLED);
  }
  const int y = box.y + box.height - int(rms / top * (box.height - 4));
  for (int x = box.x; x < box.x + box.width; x += 8)
    cv::line(img, {x, y}, {x + 4, y}, kInk, 1);
  char text[96];
  std::snprintf(text, sizeof text, "%s: rms %.4g, top %.4g", title, rms, top);
  cv::putText(img, text, {box.x + 4, box.y - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              kInk, 1, cv::LINE_AA);
}

} // namespace

cv::Mat plot_station_residuals(const HandEyeResult &r) {
  cv::Mat img(420, 820, CV_8UC3, cv::Scalar(255, 255, 255));
  panel(img, r, {40, 30, 760, 160}, "position mm", r.rms_position_mm,
        [](const StationResidual &s) { return s.position_mm; });
  panel(img, r, {40, 230, 760, 160}, "rotation deg", r.rms_rotation_deg,
        [](const StationResidual &s) { return s.rotation_deg; });
  cv::putText(img,
              "grey used, red flagged, dot: input in the other half-turn "
              "labelling",
              {40, 412}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kInk, 1, cv::LINE_AA);
  return img;
}

} // namespace poscom
