#include "poscom/train/seed_locate.h"

#include "poscom/core/error.h"
#include "poscom/train/brightness_probe.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace poscom {

namespace {

using Quad = std::array<Eigen::Vector2d, 4>;

std::string point_name(const Eigen::Vector2d &p) {
  char b[64];
  std::snprintf(b, sizeof b, "seed (%.1f, %.1f)", p.x(), p.y());
  return b;
}

// Linear image of the window, full scale 1.
cv::Mat linear_window(const cv::Mat &image, const cv::Rect &r,
                      const CameraResponse &resp) {
  cv::Mat lin = linearize_image(image(r), resp);
  lin /= image.depth() == CV_8U ? 255.0 : 65535.0;
  return lin;
}

double percentile(const cv::Mat &f, double q) {
  std::vector<float> v(f.begin<float>(), f.end<float>());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * v.size()));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// Corners from least-squares lines through the middle 70 % of each side's
// boundary pixels. Boundary pixels are the region's outermost pixel
// centres: the true edge (threshold crossing) lies half a pixel outward.
Quad refine_quad(const Quad &q, const std::vector<cv::Point> &contour) {
  const Eigen::Vector2d centre = (q[0] + q[1] + q[2] + q[3]) / 4;
  std::array<Eigen::Vector3d, 4> lines; // a x + b y = c, (a, b) outward
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = q[k], b = q[(k + 1) % 4];
    const Eigen::Vector2d d = (b - a).normalized();
    Eigen::Vector2d n(-d.y(), d.x());
    if (n.dot(a - centre) < 0)
      n = -n;
    std::vector<cv::Point2f> pts;
    for (const auto &p : contour) {
      const Eigen::Vector2d v(p.x - a.x(), p.y - a.y());
      const double t = v.dot(d) / (b - a).norm();
      if (t > 0.15 && t < 0.85 && std::abs(v.dot(n)) < 3)
        pts.emplace_back(float(p.x), float(p.y));
    }
    if (pts.size() < 5) {
      lines[k] = {n.x(), n.y(), n.dot(a)};
      continue;
    }
    cv::Vec4f l;
    cv::fitLine(pts, l, cv::DIST_HUBER, 0, 0.01, 0.01);
    Eigen::Vector2d ln(-l[1], l[0]);
    if (ln.dot(n) < 0)
      ln = -ln;
    lines[k] = {ln.x(), ln.y(), ln.dot(Eigen::Vector2d(l[2], l[3])) + 0.5};
  }
  Quad out;
  for (int k = 0; k < 4; ++k) {
    // Corner k joins side k-1 and side k.
    const Eigen::Vector3d &l1 = lines[(k + 3) % 4], &l2 = lines[k];
    Eigen::Matrix2d A;
    A << l1.x(), l1.y(), l2.x(), l2.y();
    const double det = A.determinant();
    out[k] =
        std::abs(det) > 1e-9
            ? Eigen::Vector2d(A.inverse() * Eigen::Vector2d(l1.z(), l2.z()))
            : q[k];
  }
  return out;
}

// Corners of one region: its convex hull simplified to 4 points (or the
// minimum-area rectangle when it does not reduce to 4), then refined by
// line fits to the sides (refine_quad).
Quad region_quad(const cv::Mat &labels, int label, const cv::Point &offset) {
  const cv::Mat mask = labels == label;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  const auto &c =
      *std::max_element(contours.begin(), contours.end(),
                        [](auto &a, auto &b) { return a.size() < b.size(); });
  std::vector<cv::Point> hull, poly;
  cv::convexHull(c, hull);
  const double perimeter = cv::arcLength(hull, true);
  for (double eps = 0.01; eps < 0.1 && poly.size() != 4; eps += 0.01)
    cv::approxPolyDP(hull, poly, eps * perimeter, true);
  Quad q;
  if (poly.size() == 4) {
    for (int k = 0; k < 4; ++k)
      q[k] = {double(poly[k].x), double(poly[k].y)};
  } else {
    cv::Point2f p[4];
    cv::minAreaRect(c).points(p);
    for (int k = 0; k < 4; ++k)
      q[k] = {p[k].x, p[k].y};
  }
  q = refine_quad(q, c);
  for (auto &p : q)
    p += Eigen::Vector2d(offset.x, offset.y);
  return q;
}

struct Regions {
  cv::Mat labels, stats, centroids;
  int count = 0;
  bool touches_border(int i) const {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT);
    const int y = stats.at<int>(i, cv::CC_STAT_TOP);
    return x == 0 || y == 0 ||
           x + stats.at<int>(i, cv::CC_STAT_WIDTH) >= labels.cols ||
           y + stats.at<int>(i, cv::CC_STAT_HEIGHT) >= labels.rows;
  }
  int area(int i) const { return stats.at<int>(i, cv::CC_STAT_AREA); }
};

Regions dark_regions(const cv::Mat &lin, double threshold) {
  Regions r;
  const cv::Mat dark = lin < threshold;
  r.count = cv::connectedComponentsWithStats(dark, r.labels, r.stats,
                                             r.centroids, 8, CV_32S);
  return r;
}

// The region most similar in area to `first`, nearest to it.
int partner_region(const Regions &r, int first, const SeedLocateOptions &o) {
  int best = -1;
  double best_d = 1e30;
  const Eigen::Vector2d c0(r.centroids.at<double>(first, 0),
                           r.centroids.at<double>(first, 1));
  for (int i = 1; i < r.count; ++i) {
    if (i == first || r.touches_border(i) || r.area(i) < o.min_stripe_area_px)
      continue;
    const double f = double(r.area(i)) / r.area(first);
    if (f > o.max_area_factor || f < 1 / o.max_area_factor)
      continue;
    const Eigen::Vector2d c(r.centroids.at<double>(i, 0),
                            r.centroids.at<double>(i, 1));
    if ((c - c0).norm() < best_d)
      best_d = (c - c0).norm(), best = i;
  }
  return best;
}

// The largest inner dark region and its partner.
bool stripe_pair(const Regions &r, const SeedLocateOptions &o, int *first,
                 int *second) {
  *first = -1;
  for (int i = 1; i < r.count; ++i)
    if (!r.touches_border(i) && r.area(i) >= o.min_stripe_area_px &&
        (*first < 0 || r.area(i) > r.area(*first)))
      *first = i;
  *second = *first < 0 ? -1 : partner_region(r, *first, o);
  return *second >= 0;
}

} // namespace

TargetVertices order_target_vertices(Quad a, Quad b) {
  auto centre = [](const Quad &q) { return (q[0] + q[1] + q[2] + q[3]) / 4; };
  if (centre(b).x() < centre(a).x() ||
      (centre(b).x() == centre(a).x() && centre(b).y() < centre(a).y()))
    std::swap(a, b);
  // Target +x runs from stripe 0 to stripe 1; the printed face is seen, so
  // target +y is +x turned a quarter clockwise on screen: (x, y) -> (y, -x).
  const Eigen::Vector2d ux = (centre(b) - centre(a)).normalized();
  const Eigen::Vector2d uy(ux.y(), -ux.x());
  TargetVertices v;
  for (int s = 0; s < 2; ++s) {
    const Quad &q = s ? b : a;
    const Eigen::Vector2d c = centre(q);
    for (const auto &p : q) {
      const bool px = (p - c).dot(ux) > 0, py = (p - c).dot(uy) > 0;
      const int k = py ? (px ? 2 : 3) : (px ? 1 : 0); // CCW from (-,-)
      v[4 * s + k] = p;
    }
  }
  return v;
}

TargetVertices locate_target_at_seed(const cv::Mat &image,
                                     const Eigen::Vector2d &seed,
                                     const SeedLocateOptions &o,
                                     SeedLocateStats *stats) {
  const std::string what = point_name(seed);
  if (!(seed.x() >= 0 && seed.y() >= 0 && seed.x() < image.cols &&
        seed.y() < image.rows))
    throw Error(what + ": outside the image");
  const int h = o.window_px / 2;
  const cv::Rect win = cv::Rect(static_cast<int>(seed.x()) - h,
                                static_cast<int>(seed.y()) - h, 2 * h, 2 * h) &
                       cv::Rect(0, 0, image.cols, image.rows);
  const cv::Mat lin = linear_window(image, win, o.response);
  const cv::Point s(static_cast<int>(std::lround(seed.x())) - win.x,
                    static_cast<int>(std::lround(seed.y())) - win.y);
  // The stripe is the seed's level; the card the window's bright end.
  const cv::Rect near =
      cv::Rect(s.x - o.seed_slack_px, s.y - o.seed_slack_px,
               2 * o.seed_slack_px + 1, 2 * o.seed_slack_px + 1) &
      cv::Rect(0, 0, lin.cols, lin.rows);
  double stripe_level = 0;
  cv::minMaxLoc(lin(near), &stripe_level);
  const double card_level = percentile(lin, 0.95);
  if (!(card_level > 1.15 * stripe_level + 0.01))
    throw Error(what + ": not on a target stripe (no darker region there)");
  const double threshold = 0.5 * (stripe_level + card_level);
  const Regions r = dark_regions(lin, threshold);
  int first = 0;
  for (int y = near.y; y < near.y + near.height && !first; ++y)
    for (int x = near.x; x < near.x + near.width && !first; ++x)
      first = r.labels.at<int>(y, x);
  if (stats)
    *stats = {threshold, r.count - 1};
  if (!first || r.area(first) < o.min_stripe_area_px)
    throw Error(what + ": not on a target stripe (no dark region of at least " +
                std::to_string(int(o.min_stripe_area_px)) + " px there)");
  if (r.touches_border(first))
    throw Error(what + ": the dark region runs out of the " +
                std::to_string(o.window_px) +
                " px search window: not a stripe, or raise the window");
  const int second = partner_region(r, first, o);
  if (second < 0)
    throw Error(what + ": found one stripe but not its partner");
  return order_target_vertices(region_quad(r.labels, first, win.tl()),
                               region_quad(r.labels, second, win.tl()));
}

TargetVertices locate_target_in_rect(const cv::Mat &image, const cv::Rect &rect,
                                     const SeedLocateOptions &o,
                                     SeedLocateStats *stats) {
  char name[96];
  std::snprintf(name, sizeof name, "rect %d,%d,%d,%d", rect.x, rect.y,
                rect.width, rect.height);
  if (rect.width < 8 || rect.height < 8 || rect.x < 0 || rect.y < 0 ||
      rect.x + rect.width > image.cols || rect.y + rect.height > image.rows)
    throw Error(std::string(name) + ": empty or outside the image");
  const cv::Mat lin = linear_window(image, rect, o.response);
  const double lo = percentile(lin, 0.05), hi = percentile(lin, 0.95);
  if (!(hi > 1.15 * lo + 0.01))
    throw Error(std::string(name) + ": no contrast (no target in it)");
  // A dark background inside the rect can sit between stripe and card
  // levels, so no single guess of the threshold is safe: try a ladder and
  // take the middle of the thresholds that give a pair of stripes.
  std::vector<double> valid;
  for (int i = 0; i < 32; ++i) {
    const double t = lo + (hi - lo) * (i + 0.5) / 32;
    int f = 0, g = 0;
    if (stripe_pair(dark_regions(lin, t), o, &f, &g))
      valid.push_back(t);
  }
  if (valid.empty())
    throw Error(std::string(name) +
                ": holds no pair of stripes (dark regions inside it, not "
                "touching its border, of similar area)");
  const double threshold = valid[valid.size() / 2];
  const Regions r = dark_regions(lin, threshold);
  if (stats)
    *stats = {threshold, r.count - 1};
  int first = 0, second = 0;
  stripe_pair(r, o, &first, &second);
  return order_target_vertices(region_quad(r.labels, first, rect.tl()),
                               region_quad(r.labels, second, rect.tl()));
}

} // namespace poscom
