#include "poscom/train/brightness_probe.h"

#include "poscom/core/error.h"
#include "poscom/core/gray_image.h"
#include "poscom/detect/camera_response.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

// Bilinear sample of a CV_32F image at pixel-centre coordinates.
double bilinear(const cv::Mat &f, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const double ax = x - x0, ay = y - y0;
  const float *r0 = f.ptr<float>(y0), *r1 = f.ptr<float>(y0 + 1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x0 + 1]) +
         ay * ((1 - ax) * r1[x0] + ax * r1[x0 + 1]);
}

bool inside(const cv::Mat &f, const Eigen::Vector2d &p, double border) {
  return p.x() >= border && p.y() >= border && p.x() < f.cols - 1 - border &&
         p.y() < f.rows - 1 - border;
}

double patch_mean(const cv::Mat &f, const Eigen::Vector2d &p, int side) {
  double sum = 0;
  const double h = (side - 1) / 2.0;
  for (int j = 0; j < side; ++j)
    for (int i = 0; i < side; ++i)
      sum += bilinear(f, p.x() - h + i, p.y() - h + j);
  return sum / (side * side);
}

// Probes per edge in proportion to its length (largest remainder).
std::array<int, 4> allocate(const std::array<double, 4> &len, int total) {
  const double sum = len[0] + len[1] + len[2] + len[3];
  std::array<int, 4> n{};
  std::array<double, 4> rem{};
  int used = 0;
  for (int k = 0; k < 4; ++k) {
    const double share = total * len[k] / sum;
    n[k] = static_cast<int>(share);
    rem[k] = share - n[k];
    used += n[k];
  }
  for (; used < total; ++used) {
    const int k = static_cast<int>(std::max_element(rem.begin(), rem.end()) -
                                   rem.begin());
    ++n[k], rem[k] = -1;
  }
  return n;
}

struct Images {
  cv::Mat lin, grad; // ROI, CV_32F
  Eigen::Vector2d origin;
  double full_scale = 255;
};

} // namespace

cv::Mat linearize_image(const cv::Mat &image, const CameraResponse &response) {
  check_gray_image(image, "probe image");
  check_camera_response(response);
  const int max_value = image.depth() == CV_8U ? 255 : 65535;
  const auto lut = make_linear_lut(response, max_value);
  cv::Mat out(image.size(), CV_32F);
  for (int y = 0; y < image.rows; ++y) {
    float *o = out.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      const int v = image.depth() == CV_8U ? image.at<uchar>(y, x)
                                           : image.at<uint16_t>(y, x);
      o[x] = lut[v] * max_value;
    }
  }
  return out;
}

namespace {

// Pixel box around the target that every probe reading can reach.
cv::Rect probe_box(const cv::Mat &image,
                   const std::array<Eigen::Vector2d, 8> &v, double reach) {
  Eigen::Vector2d lo = v[0], hi = v[0];
  for (const auto &p : v)
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const int x0 = std::max(0, static_cast<int>(std::floor(lo.x() - reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(lo.y() - reach)));
  const int x1 = std::min(image.cols, static_cast<int>(hi.x() + reach) + 2);
  const int y1 = std::min(image.rows, static_cast<int>(hi.y() + reach) + 2);
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

} // namespace

std::vector<BrightnessProbe>
probe_target(const cv::Mat &image,
             const std::array<Eigen::Vector2d, TargetGeometry::kVertexCount> &v,
             const ProbeOptions &o, ProbeStats *stats) {
  check_gray_image(image, "probe image");
  if (o.probes_per_region < 1 || o.patch_px < 1 || !(o.side_offset_px > 0) ||
      !(o.end_clearance >= 0 && o.end_clearance < 0.5))
    throw Error("probe options: need probes_per_region >= 1, patch_px >= 1, "
                "side_offset_px > 0, end_clearance in [0, 0.5)");
  for (const auto &p : v)
    if (!p.allFinite())
      throw Error("probe: target vertices: not finite");
  const double reach = o.side_offset_px + o.edge_search_px + o.patch_px + 3;
  ProbeStats st;
  std::vector<BrightnessProbe> out;
  const cv::Rect box = probe_box(image, v, reach);
  if (box.width < 4 || box.height < 4) {
    st.requested = 2 * o.probes_per_region;
    st.off_image = st.requested;
    if (stats)
      *stats = st;
    return out;
  }
  Images im;
  im.origin = Eigen::Vector2d(box.x, box.y);
  im.full_scale = image.depth() == CV_8U ? 255 : 65535;
  im.lin = linearize_image(image(box), o.response);
  cv::Mat gx, gy;
  cv::Sobel(im.lin, gx, CV_32F, 1, 0, 3);
  cv::Sobel(im.lin, gy, CV_32F, 0, 1, 3);
  cv::magnitude(gx, gy, im.grad);
  for (int s = 0; s < 2; ++s) {
    std::array<Eigen::Vector2d, 4> c;
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    for (int k = 0; k < 4; ++k)
      c[k] = v[4 * s + k] - im.origin, centre += c[k] / 4;
    std::array<double, 4> len;
    for (int k = 0; k < 4; ++k)
      len[k] = (c[(k + 1) % 4] - c[k]).norm();
    const double width_px = *std::min_element(len.begin(), len.end());
    const double d = std::min(o.side_offset_px, 0.3 * width_px);
    const auto count = allocate(len, o.probes_per_region);
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = c[k], b = c[(k + 1) % 4];
      Eigen::Vector2d n(-(b - a).y(), (b - a).x());
      n.normalize();
      if (n.dot(a - centre) < 0)
        n = -n; // outward, away from the stripe
      for (int i = 0; i < count[k]; ++i) {
        ++st.requested;
        const double t =
            o.end_clearance + (1 - 2 * o.end_clearance) * (i + 0.5) / count[k];
        const Eigen::Vector2d p = a + t * (b - a);
        const double border = o.patch_px / 2.0 + 1;
        if (!inside(im.lin, p - (d + o.edge_search_px) * n, border) ||
            !inside(im.lin, p + (d + o.edge_search_px) * n, border)) {
          ++st.off_image;
          continue;
        }
        double best = -1, best_s = 0;
        for (double sft = -o.edge_search_px; sft <= o.edge_search_px + 1e-9;
             sft += 0.25) {
          const Eigen::Vector2d q = p + sft * n;
          const double g = bilinear(im.grad, q.x(), q.y());
          if (g > best)
            best = g, best_s = sft;
        }
        BrightnessProbe pr;
        pr.stripe = s, pr.edge = k;
        const Eigen::Vector2d e = p + best_s * n;
        pr.edge_px = e + im.origin;
        const double in = patch_mean(im.lin, e - d * n, o.patch_px);
        const double outv = patch_mean(im.lin, e + d * n, o.patch_px);
        pr.min_brightness = std::min(in, outv);
        pr.max_brightness = std::max(in, outv);
        pr.gradient = best;
        if (pr.max_brightness >= o.saturation_level * im.full_scale) {
          ++st.saturated;
          continue;
        }
        if (!(pr.max_brightness - pr.min_brightness > 0.004 * im.full_scale)) {
          ++st.no_contrast;
          continue;
        }
        pr.ratio = pr.min_brightness / pr.max_brightness;
        out.push_back(pr);
        ++st.valid;
      }
    }
  }
  if (stats)
    *stats = st;
  return out;
}

} // namespace poscom
