#include "poscom/stereo/board_calibration.h"

#include "poscom/core/error.h"
#include "poscom/stereo/pinhole_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace poscom {

namespace {

cv::Mat to_8bit(const cv::Mat &gray) {
  if (gray.type() == CV_8UC1)
    return gray;
  if (gray.type() != CV_16UC1)
    throw Error("image: type: board detection needs 8- or 16-bit gray");
  cv::Mat out;
  gray.convertTo(out, CV_8U, 1.0 / 257);
  return out;
}

/// Sub-pixel corner as cv::cornerSubPix finds it (the point every
/// gradient around it is orthogonal to: sum w g g^T (p - q) = 0), but on
/// the image's own pixels and with weights (1 - r^2/R^2)^2 over the whole
/// disc of radius R about the estimate: a weight that falls to zero at the
/// disc's rim is point-symmetric about the estimate whatever its sub-pixel
/// phase, as an X-junction is under any perspective; a window cut about the
/// rounded estimate is not, and biased the corner with its phase. Some bias
/// is left (refine_corners), smaller the larger R. `start` if it does not
/// converge or leaves the disc.
cv::Point2f gradient_corner(const cv::Mat &gx, const cv::Mat &gy,
                            cv::Point2f start, double R) {
  Eigen::Vector2d q(start.x, start.y);
  const double R2 = R * R;
  for (int it = 0; it < 50; ++it) {
    // Plain sums, not Eigen 2x2 products: the same operations in the same
    // order (the same corners), the sanitizer build's chessboard test 193 s
    // instead of 209.
    double a00 = 0, a01 = 0, a11 = 0, b0 = 0, b1 = 0;
    const int y0 = std::max(1, int(std::ceil(q.y() - R)));
    const int y1 = std::min(gx.rows - 2, int(std::floor(q.y() + R)));
    const int x0 = std::max(1, int(std::ceil(q.x() - R)));
    const int x1 = std::min(gx.cols - 2, int(std::floor(q.x() + R)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - q.x(), dy = y - q.y();
        const double r2 = dx * dx + dy * dy;
        if (r2 >= R2)
          continue;
        const double u = 1 - r2 / R2;
        const double g0 = gx.at<float>(y, x), g1 = gy.at<float>(y, x);
        const double w0 = (u * u) * g0, w1 = (u * u) * g1;
        const double G00 = w0 * g0, G01 = w0 * g1, G10 = w1 * g0, G11 = w1 * g1;
        a00 += G00;
        a01 += G01;
        a11 += G11;
        b0 += G00 * x + G01 * y;
        b1 += G10 * x + G11 * y;
      }
    Eigen::Matrix2d A;
    A << a00, a01, a01, a11;
    const Eigen::Vector2d b(b0, b1);
    if (!(std::abs(A.determinant()) > 1e-12 * A.squaredNorm()))
      return start;
    const Eigen::Vector2d qn = A.inverse() * b;
    if (!qn.allFinite() || (qn - Eigen::Vector2d(start.x, start.y)).norm() > R)
      return start;
    const double step = (qn - q).norm();
    q = qn;
    if (step < 1e-6)
      break;
  }
  return {float(q.x()), float(q.y())};
}

/// Sub-pixel corners by gradient_corner() on a copy blurred by 1.5 px, the
/// disc filling 90 % of `free_fraction` of the corner spacing (how far from
/// a corner the image shows only its four squares: a chessboard's whole
/// spacing; ChArUco: to the nearest marker corner, sqrt 2 times the margin)
/// less the blur's reach. This is the start of refine_on_grid_lines(): on
/// the rendered pairs of test_board_calibration (blur 0.6 px, 1 DN noise)
/// it leaves the corners 0.0056 px off the true ones (0.0036 px of it
/// sensor noise, the rest locked to the pixel grid: see board_grid_lines.h),
/// and it is the result where the grid lines cannot be fitted. A disc cut
/// by the image border is not symmetric: corners there keep a bias.
void refine_corners(const cv::Mat &g8, std::vector<cv::Point2f> &px,
                    double free_fraction) {
  if (px.size() < 2)
    return;
  double spacing = 1e30;
  for (size_t a = 0; a < px.size(); ++a)
    for (size_t b = a + 1; b < px.size(); ++b)
      spacing = std::min(spacing, double(cv::norm(px[a] - px[b])));
  const double sigma = 1.5;
  const double R = std::max(3.0, 0.9 * spacing * free_fraction - 2 * sigma);
  cv::Mat smooth;
  g8.convertTo(smooth, CV_32F);
  cv::GaussianBlur(smooth, smooth, cv::Size(0, 0), sigma);
  cv::Mat gx, gy;
  cv::Sobel(smooth, gx, CV_32F, 1, 0, 1, 0.5);
  cv::Sobel(smooth, gy, CV_32F, 0, 1, 1, 0.5);
  for (cv::Point2f &p : px)
    p = gradient_corner(gx, gy, p, R);
}

BoardDetection detect_chessboard(const cv::Mat &gray, const cv::Mat &g8,
                                 const BoardSpec &b) {
  BoardDetection d;
  const cv::Size grid(b.cols, b.rows);
  // The classic detector takes ~10 ms on a 1280x1024 image, the sector
  // based one ~0.7 s but finds boards the other misses (strong tilt, blur).
  if (!cv::findChessboardCorners(g8, grid, d.px,
                                 cv::CALIB_CB_ADAPTIVE_THRESH |
                                     cv::CALIB_CB_NORMALIZE_IMAGE |
                                     cv::CALIB_CB_FAST_CHECK) &&
      !cv::findChessboardCornersSB(g8, grid, d.px,
                                   cv::CALIB_CB_NORMALIZE_IMAGE))
    return {};
  // Either end of the grid may come first (COLS != ROWS leaves only that
  // half turn): corner 0 is the top-left one of a board held upright.
  const cv::Point2f span = d.px.back() - d.px.front();
  if (span.x + span.y < 0)
    std::reverse(d.px.begin(), d.px.end());
  refine_corners(g8, d.px, 1.0);
  d.ids.resize(d.px.size());
  for (size_t k = 0; k < d.ids.size(); ++k)
    d.ids[k] = int(k);
  d.lines = refine_on_grid_lines(gray, b.cols, b.rows, d.ids, d.px);
  d.found = true;
  return d;
}

BoardDetection detect_charuco(const cv::Mat &gray, const cv::Mat &g8,
                              const BoardSpec &b, int min_corners) {
  const auto board = charuco_board(b);
  std::vector<std::vector<cv::Point2f>> markers;
  std::vector<int> marker_ids;
  cv::aruco::detectMarkers(g8, board->dictionary, markers, marker_ids);
  if (marker_ids.empty())
    return {};
  BoardDetection d;
  cv::aruco::interpolateCornersCharuco(markers, marker_ids, g8, board, d.px,
                                       d.ids);
  refine_corners(g8, d.px, std::sqrt(0.5) * (1 - b.marker_mm / b.square_mm));
  GridLineOptions lines;
  lines.free_fraction = 0.5 * (1 - b.marker_mm / b.square_mm);
  d.lines = refine_on_grid_lines(gray, b.squares_x() - 1, b.squares_y() - 1,
                                 d.ids, d.px, lines);
  d.found = int(d.ids.size()) >= min_corners;
  return d;
}

/// Object and image points of a set of views, as OpenCV takes them.
struct ViewPoints {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img[2];
  std::vector<std::vector<int>> ids; ///< corner ids (stereo_views only)
  std::vector<int> pair_index;
};

ViewPoints mono_views(const std::vector<BoardPair> &pairs, int v,
                      const std::vector<cv::Point3f> &X) {
  ViewPoints out;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const BoardDetection &d = pairs[i].view[v];
    if (!d.found)
      continue;
    out.obj.emplace_back();
    out.img[0].push_back(d.px);
    for (int id : d.ids)
      out.obj.back().push_back(X.at(size_t(id)));
    out.pair_index.push_back(int(i));
  }
  return out;
}

/// The corners seen in both views of each pair (ChArUco views are often
/// partial), pairs with fewer than min_corners in common left out.
ViewPoints stereo_views(const std::vector<BoardPair> &pairs,
                        const std::vector<cv::Point3f> &X, int min_corners,
                        BoardCalibrationStats &st) {
  ViewPoints out;
  for (size_t i = 0; i < pairs.size(); ++i) {
    const BoardDetection &l = pairs[i].view[0], &r = pairs[i].view[1];
    std::vector<cv::Point3f> obj;
    std::vector<cv::Point2f> pl, pr;
    std::vector<int> ids;
    for (size_t a = 0; l.found && r.found && a < l.ids.size(); ++a) {
      const auto it = std::find(r.ids.begin(), r.ids.end(), l.ids[a]);
      if (it == r.ids.end())
        continue;
      obj.push_back(X.at(size_t(l.ids[a])));
      ids.push_back(l.ids[a]);
      pl.push_back(l.px[a]);
      pr.push_back(r.px[size_t(it - r.ids.begin())]);
    }
    if (int(obj.size()) < min_corners) {
      st.skipped.push_back(pairs[i].name);
      continue;
    }
    out.obj.push_back(obj);
    out.img[0].push_back(pl);
    out.img[1].push_back(pr);
    out.ids.push_back(ids);
    out.pair_index.push_back(int(i));
  }
  return out;
}

cv::TermCriteria tight(int iterations) {
  return {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, iterations, 1e-12};
}

Eigen::Isometry3d isometry(const cv::Mat &rvec, const cv::Mat &tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k)
      T.linear()(r, k) = R.at<double>(r, k);
    T.translation()[r] = tvec.at<double>(r);
  }
  return T;
}

/// Reprojection residuals of the board corners in both views for the
/// board pose T_left_board (left block, then right block).
Eigen::VectorXd pose_residuals(const PinholeStereo &p,
                               const Eigen::Isometry3d &T,
                               const std::vector<cv::Point3f> &obj,
                               const std::vector<cv::Point2f> *img) {
  const size_t n = obj.size();
  Eigen::VectorXd r(4 * n);
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d Xl = T * Eigen::Vector3d(obj[k].x, obj[k].y, 0);
    const auto a = p.left.project(Xl), b = p.right.project(p.R * Xl + p.T);
    // A corner that does not project (behind a camera) costs a lot.
    const Eigen::Vector2d big(1e3, 1e3);
    r.segment<2>(2 * k) =
        (a ? *a : big) - Eigen::Vector2d(img[0][k].x, img[0][k].y);
    r.segment<2>(2 * (n + k)) =
        (b ? *b : big) - Eigen::Vector2d(img[1][k].x, img[1][k].y);
  }
  return r;
}

Eigen::Isometry3d perturbed(const Eigen::Isometry3d &T,
                            const Eigen::Matrix<double, 6, 1> &d) {
  Eigen::Isometry3d out = T;
  const Eigen::Vector3d w = d.head<3>();
  if (w.norm() > 0)
    out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()) * T.linear();
  out.translation() += d.tail<3>();
  return out;
}

/// Board pose on both views at once (Levenberg-Marquardt, numeric
/// Jacobian): stereoCalibrate's own poses are not returned by OpenCV 4.6,
/// and a left-only solvePnP pose would inflate the right residuals.
Eigen::Isometry3d refine_board_pose(const PinholeStereo &p, Eigen::Isometry3d T,
                                    const std::vector<cv::Point3f> &obj,
                                    const std::vector<cv::Point2f> *img) {
  Eigen::VectorXd r = pose_residuals(p, T, obj, img);
  double lambda = 1e-3;
  for (int it = 0; it < 30; ++it) {
    Eigen::MatrixXd J(r.size(), 6);
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d[k] = k < 3 ? 1e-7 : 1e-5; // rad, mm
      J.col(k) = (pose_residuals(p, perturbed(T, d), obj, img) -
                  pose_residuals(p, perturbed(T, -d), obj, img)) /
                 (2 * d[k]);
    }
    Eigen::Matrix<double, 6, 6> A = J.transpose() * J;
    A.diagonal() *= 1 + lambda;
    const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(J.transpose() * r);
    const Eigen::Isometry3d Tn = perturbed(T, step);
    const Eigen::VectorXd rn = pose_residuals(p, Tn, obj, img);
    if (rn.squaredNorm() < r.squaredNorm()) {
      const bool done =
          r.squaredNorm() - rn.squaredNorm() < 1e-12 * r.squaredNorm();
      T = Tn;
      r = rn;
      lambda *= 0.1;
      if (done)
        break;
    } else {
      lambda *= 10;
    }
  }
  return T;
}

cv::Mat to_cv(const Eigen::Matrix3d &R) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      m.at<double>(r, k) = R(r, k);
  return m;
}

cv::Mat to_cv(const Eigen::Vector3d &t) {
  return (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
}

/// The report of calibrate_pinhole on the corners in the left camera frame:
/// camera 1 at the origin, camera 2 through R, T. The board poses are taken
/// as known there, so the parameter deviations are a lower bound.
CalibrationReport board_report(const PinholeStereo &p, const cv::Mat K[2],
                               const cv::Mat D[2],
                               const std::vector<Correspondence> &c,
                               const BoardCalibrationOptions &o) {
  CalibrationReport rep;
  rep.model = "pinhole";
  rep.points = int(c.size());
  std::vector<Eigen::Vector3d> X;
  for (const auto &q : c)
    X.push_back(q.world_mm);
  rep.volume_min_mm = rep.volume_max_mm = X.at(0);
  for (const auto &x : X) {
    rep.volume_min_mm = rep.volume_min_mm.cwiseMin(x);
    rep.volume_max_mm = rep.volume_max_mm.cwiseMax(x);
  }
  const std::array<Eigen::VectorXd, 2> th = {
      pack_pinhole_theta(K[0], D[0], cv::Mat::eye(3, 3, CV_64F),
                         cv::Mat::zeros(3, 1, CV_64F)),
      pack_pinhole_theta(K[1], D[1], to_cv(p.R), to_cv(p.T))};
  std::array<CameraFunction, 2> fns;
  std::array<Eigen::MatrixXd, 2> cov;
  for (int v = 0; v < 2; ++v) {
    std::vector<Eigen::Vector2d> px;
    for (const auto &q : c)
      px.push_back(q.px[v]);
    fns[v] = pinhole_camera_function(o.image_width, o.image_height);
    CameraReport &cr = rep.cameras[v];
    fill_camera_report(fns[v], th[v], X, px, o.outlier_sigma, cr);
    cr.param_names = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2",
                      "k3", "rx", "ry", "rz", "tx", "ty", "tz"};
    cov[v] = parameter_covariance(fns[v], th[v], X, px);
    cr.param_stddev = cov[v].diagonal().cwiseMax(0).cwiseSqrt();
  }
  predict_3d_uncertainty(fns, th, cov, o.uncertainty_grid, o.image_width,
                         o.image_height, rep);
  return rep;
}

void check_options(const BoardCalibrationOptions &o,
                   const std::string &source) {
  if (o.image_width <= 0 || o.image_height <= 0)
    throw Error(source + ": image size: unknown");
  if (o.board.corner_count() <= 0 || !(o.board.square_mm > 0))
    throw Error(source + ": board: no board given");
  if (o.min_pairs < 3)
    throw Error(source + ": min_pairs: must be >= 3");
}

} // namespace

BoardDetection detect_board(const cv::Mat &gray, const BoardSpec &board,
                            int min_corners) {
  const cv::Mat g8 = to_8bit(gray);
  try {
    return board.kind == BoardSpec::Kind::kChessboard
               ? detect_chessboard(gray, g8, board)
               : detect_charuco(gray, g8, board, min_corners);
  } catch (const cv::Exception &e) {
    throw Error("image: board detection: OpenCV failed (" + std::string(e.err) +
                ")");
  }
}

namespace {

/// Stage 1: each camera alone from every image it found the board in.
void calibrate_cameras(const std::vector<BoardPair> &pairs,
                       const std::vector<cv::Point3f> &X,
                       const BoardCalibrationOptions &o, int dist_flags,
                       const std::string &source, cv::Mat K[2], cv::Mat D[2],
                       BoardCalibrationStats &st) {
  for (int v = 0; v < 2; ++v) {
    const ViewPoints m = mono_views(pairs, v, X);
    st.views_found[v] = int(m.obj.size());
    if (st.views_found[v] < o.min_pairs)
      throw Error(source + ": camera " + std::to_string(v + 1) +
                  ": board found in " + std::to_string(st.views_found[v]) +
                  " images, need at least " + std::to_string(o.min_pairs));
    std::vector<cv::Mat> rv, tv;
    st.mono_rms_px[v] = cv::calibrateCamera(
        m.obj, m.img[0], cv::Size(o.image_width, o.image_height), K[v], D[v],
        rv, tv, dist_flags, tight(100));
  }
}

/// Stage 2: both cameras and the extrinsics jointly, from stage 1.
PinholeStereo calibrate_pair(const ViewPoints &s,
                             const BoardCalibrationOptions &o, int dist_flags,
                             const std::string &source, cv::Mat K[2],
                             cv::Mat D[2], BoardCalibrationStats &st) {
  cv::Mat R, T, E, F;
  st.stereo_rms_px = cv::stereoCalibrate(
      s.obj, s.img[0], s.img[1], K[0], D[0], K[1], D[1],
      cv::Size(o.image_width, o.image_height), R, T, E, F,
      cv::CALIB_USE_INTRINSIC_GUESS | dist_flags, tight(200));
  PinholeStereo p;
  p.left = pinhole_camera_from_cv(K[0], D[0], o.image_width, o.image_height);
  p.right = pinhole_camera_from_cv(K[1], D[1], o.image_width, o.image_height);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k)
      p.R(r, k) = R.at<double>(r, k);
    p.T[r] = T.at<double>(r);
  }
  PinholeStereoModel check(p, source);
  return p;
}

/// Stage 3: every board's pose on both views; its corners in the left
/// camera frame for the report.
void place_corners(const ViewPoints &s, const cv::Mat K[2], const cv::Mat D[2],
                   BoardCalibration &out) {
  for (size_t i = 0; i < s.obj.size(); ++i) {
    cv::Mat rv, tv;
    cv::solvePnP(s.obj[i], s.img[0][i], K[0], D[0], rv, tv);
    const std::vector<cv::Point2f> img[2] = {s.img[0][i], s.img[1][i]};
    const Eigen::Isometry3d T =
        refine_board_pose(out.params, isometry(rv, tv), s.obj[i], img);
    out.left_from_board.push_back(T);
    for (size_t k = 0; k < s.obj[i].size(); ++k) {
      Correspondence c;
      const cv::Point3f &q = s.obj[i][k];
      c.world_mm = T * Eigen::Vector3d(q.x, q.y, q.z);
      c.px[0] = {s.img[0][i][k].x, s.img[0][i][k].y};
      c.px[1] = {s.img[1][i][k].x, s.img[1][i][k].y};
      c.frame = s.pair_index[i];
      c.id = s.ids[i][k];
      out.corners.push_back(c);
    }
  }
}

} // namespace

BoardCalibration calibrate_boards(const std::vector<BoardPair> &pairs,
                                  const BoardCalibrationOptions &o,
                                  const std::string &source) {
  check_options(o, source);
  BoardCalibration out;
  BoardCalibrationStats &st = out.stats;
  st.pairs_given = int(pairs.size());
  const std::vector<cv::Point3f> X = board_corners_mm(o.board);
  const int dist_flags = o.fit_k3 ? 0 : cv::CALIB_FIX_K3;
  cv::Mat K[2], D[2];
  try {
    calibrate_cameras(pairs, X, o, dist_flags, source, K, D, st);
    const ViewPoints s = stereo_views(pairs, X, o.min_corners, st);
    st.pairs_used = int(s.obj.size());
    if (st.pairs_used < o.min_pairs)
      throw Error(source + ": pairs: board found in both views of " +
                  std::to_string(st.pairs_used) + " pairs, need at least " +
                  std::to_string(o.min_pairs));
    out.params = calibrate_pair(s, o, dist_flags, source, K, D, st);
    place_corners(s, K, D, out);
    out.report = board_report(out.params, K, D, out.corners, o);
    for (int v = 0; v < 2; ++v)
      out.report.cameras[v].staged_rms_px = st.mono_rms_px[v];
  } catch (const cv::Exception &e) {
    throw Error(source + ": board calibration: OpenCV failed (" +
                std::string(e.err) + ")");
  }
  return out;
}

std::string format_board_stats(const BoardCalibrationStats &s) {
  std::ostringstream o;
  char b[256];
  std::snprintf(b, sizeof b,
                "board: %d of %d pairs used (board in %d left, %d right "
                "images); calibrateCamera rms %.4f / %.4f px, "
                "stereoCalibrate rms %.4f px\n",
                s.pairs_used, s.pairs_given, s.views_found[0], s.views_found[1],
                s.mono_rms_px[0], s.mono_rms_px[1], s.stereo_rms_px);
  o << b;
  for (const auto &n : s.skipped)
    o << "  skipped " << n << ": board not found in both views\n";
  return o.str();
}

} // namespace poscom
