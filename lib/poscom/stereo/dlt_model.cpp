#include "poscom/stereo/dlt_model.h"

#include "poscom/core/error.h"
#include "poscom/stereo/file_storage_fields.h"

#include <Eigen/Dense>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace poscom {

std::vector<double> DltCamera::terms(int order, double f, double g,
                                     std::vector<double> *d_f,
                                     std::vector<double> *d_g) {
  std::vector<double> t(term_count(order)), tf, tg;
  if (d_f || d_g) {
    tf.resize(t.size());
    tg.resize(t.size());
  }
  terms_into(order, f, g, t.data(), d_f ? tf.data() : nullptr,
             d_g ? tg.data() : nullptr);
  if (d_f)
    *d_f = tf;
  if (d_g)
    *d_g = tg;
  return t;
}

void DltCamera::terms_into(int order, double f, double g, double *t,
                           double *d_f, double *d_g) {
  // Powers once, no pow(): this runs inside every Newton step.
  double fp[kMaxOrder + 2], gp[kMaxOrder + 2];
  fp[0] = gp[0] = 1;
  for (int k = 1; k <= order; ++k) {
    fp[k] = fp[k - 1] * f;
    gp[k] = gp[k - 1] * g;
  }
  int m = 0;
  for (int n = 0; n <= order; ++n)
    for (int j = 0; j <= n; ++j, ++m) {
      const int i = n - j; // f^i g^j
      t[m] = fp[i] * gp[j];
      if (d_f)
        d_f[m] = i ? i * fp[i - 1] * gp[j] : 0.0;
      if (d_g)
        d_g[m] = j ? j * fp[i] * gp[j - 1] : 0.0;
    }
}

void DltCamera::set_order(int o) {
  order = o;
  df.assign(term_count(o), 0.0);
  dg.assign(term_count(o), 0.0);
}

const char *to_string(DltLens lens) {
  return lens == DltLens::kBrown ? "brown" : "polynomial";
}

namespace {

// OpenCV's 5-term distortion of a normalised point, and optionally its
// Jacobian.
Eigen::Vector2d brown_of(const std::array<double, 5> &k,
                         const Eigen::Vector2d &p,
                         Eigen::Matrix2d *J = nullptr) {
  const double x = p.x(), y = p.y(), r2 = x * x + y * y;
  const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3], k3 = k[4];
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  if (J) {
    const double dr = k1 + r2 * (2 * k2 + 3 * k3 * r2); // d radial / d r2
    (*J)(0, 0) = radial + 2 * x * x * dr + 2 * p1 * y + 6 * p2 * x;
    (*J)(0, 1) = 2 * x * y * dr + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 0) = 2 * x * y * dr + 2 * p1 * x + 2 * p2 * y;
    (*J)(1, 1) = radial + 2 * y * y * dr + 6 * p1 * y + 2 * p2 * x;
  }
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

} // namespace

Eigen::Vector2d DltCamera::brown(const Eigen::Vector2d &FG) const {
  return brown_of(k, FG);
}

Eigen::Vector2d DltCamera::correct(const Eigen::Vector2d &fg) const {
  if (lens == DltLens::kBrown) {
    // Newton from the measured point: converges in 3-5 steps over the
    // image of a lens as the rendered ones (|k1| <= 0.1).
    Eigen::Vector2d x = fg;
    for (int it = 0; it < 50; ++it) {
      Eigen::Matrix2d J;
      const Eigen::Vector2d r = brown_of(k, x, &J) - fg;
      if (r.squaredNorm() < 1e-30)
        return x;
      if (std::abs(J.determinant()) < 1e-6)
        break; // the lens model folds over here
      x -= J.inverse() * r;
      if (!x.allFinite() || x.norm() > 1e3)
        break;
    }
    if (x.allFinite() && (brown_of(k, x) - fg).norm() < 1e-12)
      return x;
    return Eigen::Vector2d::Constant(NAN);
  }
  double t[kMaxTerms];
  terms_into(order, fg.x(), fg.y(), t);
  double F = fg.x(), G = fg.y();
  for (size_t k = 0; k < df.size(); ++k) {
    F += df[k] * t[k];
    G += dg[k] * t[k];
  }
  return {F, G};
}

std::optional<Eigen::Vector2d>
DltCamera::uncorrect(const Eigen::Vector2d &FG) const {
  if (lens == DltLens::kBrown)
    return brown_of(k, FG);
  Eigen::Vector2d x = FG;
  double t[kMaxTerms], tf[kMaxTerms], tg[kMaxTerms];
  for (int it = 0; it < 50; ++it) {
    terms_into(order, x.x(), x.y(), t, tf, tg);
    Eigen::Vector2d r(x.x() - FG.x(), x.y() - FG.y());
    Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
    for (size_t k = 0; k < df.size(); ++k) {
      r.x() += df[k] * t[k];
      r.y() += dg[k] * t[k];
      J(0, 0) += df[k] * tf[k];
      J(0, 1) += df[k] * tg[k];
      J(1, 0) += dg[k] * tf[k];
      J(1, 1) += dg[k] * tg[k];
    }
    if (r.squaredNorm() < 1e-30)
      return x;
    if (std::abs(J.determinant()) < 1e-6)
      return std::nullopt; // the polynomial folds over here
    x -= J.inverse() * r;
    if (!x.allFinite() || x.norm() > 1e3)
      return std::nullopt;
  }
  if ((correct(x) - FG).norm() < 1e-12)
    return x;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> DltCamera::dlt(const Eigen::Vector3d &Xn) const {
  const double den = a[8] * Xn.x() + a[9] * Xn.y() + a[10] * Xn.z() + 1;
  if (std::abs(den) < 1e-12)
    return std::nullopt;
  return Eigen::Vector2d(
      (a[0] * Xn.x() + a[1] * Xn.y() + a[2] * Xn.z() + a[3]) / den,
      (a[4] * Xn.x() + a[5] * Xn.y() + a[6] * Xn.z() + a[7]) / den);
}

Eigen::Matrix3d DltCamera::pixel_denormalisation() const {
  Eigen::Matrix3d N = Eigen::Matrix3d::Identity();
  N(0, 0) = pixel_scale_px.x();
  N(1, 1) = pixel_scale_px.y();
  N(0, 2) = pixel_offset_px.x();
  N(1, 2) = pixel_offset_px.y();
  return N;
}

Eigen::Matrix4d DltStereo::world_normalisation() const {
  Eigen::Matrix4d W = Eigen::Matrix4d::Identity();
  for (int k = 0; k < 3; ++k) {
    W(k, k) = 1.0 / world_scale_mm[k];
    W(k, 3) = -world_offset_mm[k] / world_scale_mm[k];
  }
  return W;
}

Eigen::Matrix<double, 3, 4> dlt_matrix(const DltCamera &c) {
  Eigen::Matrix<double, 3, 4> A;
  A << c.a[0], c.a[1], c.a[2], c.a[3], c.a[4], c.a[5], c.a[6], c.a[7], c.a[8],
      c.a[9], c.a[10], 1.0;
  return A;
}

std::array<double, 11> dlt_parameters(const Eigen::Matrix<double, 3, 4> &P) {
  const Eigen::Matrix<double, 3, 4> A = P / P(2, 3);
  std::array<double, 11> a{};
  for (int k = 0; k < 11; ++k)
    a[k] = A(k / 4, k % 4);
  return a;
}

namespace {

// RQ decomposition M = K R with K upper triangular, positive diagonal.
Eigen::Isometry3d left_camera_pose(Eigen::Matrix<double, 3, 4> P) {
  if (P.leftCols<3>().determinant() < 0)
    P = -P;
  const Eigen::Matrix3d M = P.leftCols<3>();
  Eigen::Matrix3d flip = Eigen::Matrix3d::Zero();
  flip(0, 2) = flip(1, 1) = flip(2, 0) = 1;
  Eigen::HouseholderQR<Eigen::Matrix3d> qr((flip * M).transpose());
  const Eigen::Matrix3d Q = qr.householderQ();
  const Eigen::Matrix3d Rr = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d K = flip * Rr.transpose() * flip;
  Eigen::Matrix3d R = flip * Q.transpose();
  const Eigen::Matrix3d D = K.diagonal().cwiseSign().asDiagonal();
  K = K * D;
  R = D * R;
  const Eigen::Vector3d C = -M.inverse() * P.col(3);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R.transpose(); // world_from_camera
  T.translation() = C;
  return T;
}

void check_finite(const double *v, int n, const std::string &source,
                  const std::string &field) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw Error(source + ": " + field + ": not finite");
}

} // namespace

DltStereoModel::DltStereoModel(DltStereo params, const std::string &source)
    : p_(std::move(params)) {
  source_ = source;
  check_image_size_range(p_.image_width, p_.image_height, source);
  check_finite(p_.world_offset_mm.data(), 3, source, "world_offset_mm");
  check_finite(p_.world_scale_mm.data(), 3, source, "world_scale_mm");
  if ((p_.world_scale_mm.array() == 0).any())
    throw Error(source + ": world_scale_mm: zero scale");
  for (int v = 0; v < 2; ++v) {
    const DltCamera &c = p_.cam[v];
    const std::string cam = "cam" + std::to_string(v + 1);
    check_finite(c.a.data(), 11, source, cam + "_dlt");
    if (c.order < 0 || c.order > DltCamera::kMaxOrder ||
        int(c.df.size()) != DltCamera::term_count(c.order) ||
        int(c.dg.size()) != DltCamera::term_count(c.order))
      throw Error(source + ": " + cam +
                  "_df: coefficient count does not match lens_order");
    check_finite(c.df.data(), int(c.df.size()), source, cam + "_df");
    check_finite(c.dg.data(), int(c.dg.size()), source, cam + "_dg");
    check_finite(c.k.data(), 5, source, cam + "_lens_k");
    check_finite(c.pixel_offset_px.data(), 2, source, cam + "_pixel_offset_px");
    check_finite(c.pixel_scale_px.data(), 2, source, cam + "_pixel_scale_px");
    if ((c.pixel_scale_px.array() == 0).any())
      throw Error(source + ": " + cam + "_pixel_scale_px: zero scale");
    P_[v] =
        c.pixel_denormalisation() * dlt_matrix(c) * p_.world_normalisation();
    const double det = P_[v].leftCols<3>().determinant();
    if (!(std::abs(det) > 1e-12 * std::pow(P_[v].leftCols<3>().norm(), 3)))
      throw Error(source + ": " + cam + "_dlt: degenerate (rank < 3)");
    depth_sign_[v] = det > 0 ? 1.0 : -1.0;
  }
  if (p_.cam[0].lens != p_.cam[1].lens)
    throw Error(source + ": lens_model: the two cameras differ");
  world_from_left_ = left_camera_pose(P_[0]);
}

std::optional<Eigen::Vector2d>
DltStereoModel::project(int view, const Eigen::Vector3d &X) const {
  if (!(P_[view].row(2).dot(X.homogeneous()) * depth_sign_[view] > 0))
    return std::nullopt;
  const DltCamera &c = p_.cam[view];
  const auto FG = c.dlt(p_.normalise_world(X));
  if (!FG)
    return std::nullopt;
  const auto fg = c.uncorrect(*FG);
  if (!fg)
    return std::nullopt;
  return Eigen::Vector2d(fg->cwiseProduct(c.pixel_scale_px) +
                         c.pixel_offset_px);
}

std::optional<Eigen::Vector2d>
DltStereoModel::undistort(int view, const Eigen::Vector2d &px) const {
  const DltCamera &c = p_.cam[view];
  const Eigen::Vector2d fg =
      (px - c.pixel_offset_px).cwiseQuotient(c.pixel_scale_px);
  const Eigen::Vector2d FG = c.correct(fg);
  if (!FG.allFinite())
    return std::nullopt;
  return Eigen::Vector2d(FG.cwiseProduct(c.pixel_scale_px) + c.pixel_offset_px);
}

std::optional<Eigen::Vector2d>
DltStereoModel::distort(int view, const Eigen::Vector2d &ideal_px) const {
  const DltCamera &c = p_.cam[view];
  const auto fg = c.uncorrect(
      (ideal_px - c.pixel_offset_px).cwiseQuotient(c.pixel_scale_px));
  if (!fg)
    return std::nullopt;
  return Eigen::Vector2d(fg->cwiseProduct(c.pixel_scale_px) +
                         c.pixel_offset_px);
}

namespace {

template <size_t N>
void put(cv::FileStorage &fs, const std::string &key,
         const std::array<double, N> &v) {
  fs << key
     << cv::Mat(1, static_cast<int>(N), CV_64F, const_cast<double *>(v.data()));
}
void put(cv::FileStorage &fs, const std::string &key, const double *v, int n) {
  fs << key << cv::Mat(1, n, CV_64F, const_cast<double *>(v));
}
template <size_t N>
void get(const cv::FileStorage &fs, const std::string &key,
         const std::string &source, std::array<double, N> &out) {
  const auto v = detail::read_values(fs, key, N, source);
  std::copy(v.begin(), v.end(), out.begin());
}
void get(const cv::FileStorage &fs, const std::string &key,
         const std::string &source, double *out, int n) {
  const auto v = detail::read_values(fs, key, n, source);
  std::copy(v.begin(), v.end(), out);
}

} // namespace

DltStereo read_dlt_stereo(const cv::FileStorage &fs,
                          const std::string &source) {
  DltStereo p;
  p.image_width = detail::read_int(fs, "image_width", source);
  p.image_height = detail::read_int(fs, "image_height", source);
  get(fs, "world_offset_mm", source, p.world_offset_mm.data(), 3);
  get(fs, "world_scale_mm", source, p.world_scale_mm.data(), 3);
  DltLens lens = DltLens::kPolynomial;
  if (detail::has_key(fs, "lens_model")) {
    if (!fs["lens_model"].isString())
      throw Error(source + ": lens_model: not a string");
    const std::string m = static_cast<std::string>(fs["lens_model"]);
    if (m == "brown")
      lens = DltLens::kBrown;
    else if (m != "polynomial")
      throw Error(source + ": lens_model: '" + m +
                  "' is not polynomial or brown");
  }
  const int order =
      lens == DltLens::kPolynomial && detail::has_key(fs, "lens_order")
          ? detail::read_int(fs, "lens_order", source)
          : 3;
  if (order < 0 || order > 7)
    throw Error(source + ": lens_order: must be 0..7");
  const int nt = DltCamera::term_count(order);
  for (int v = 0; v < 2; ++v) {
    const std::string cam = "cam" + std::to_string(v + 1);
    p.cam[v].set_order(order);
    p.cam[v].lens = lens;
    get(fs, cam + "_dlt", source, p.cam[v].a);
    if (lens == DltLens::kBrown) {
      get(fs, cam + "_lens_k", source, p.cam[v].k);
    } else {
      get(fs, cam + "_df", source, p.cam[v].df.data(), nt);
      get(fs, cam + "_dg", source, p.cam[v].dg.data(), nt);
    }
    get(fs, cam + "_pixel_offset_px", source, p.cam[v].pixel_offset_px.data(),
        2);
    get(fs, cam + "_pixel_scale_px", source, p.cam[v].pixel_scale_px.data(), 2);
  }
  if (detail::has_key(fs, "points"))
    p.points = detail::read_int(fs, "points", source);
  if (detail::has_key(fs, "rms_px"))
    get(fs, "rms_px", source, p.rms_px);
  return p;
}

void write_dlt_stereo(cv::FileStorage &fs, const DltStereo &p) {
  fs << "model"
     << "dlt";
  fs << "image_width" << p.image_width << "image_height" << p.image_height;
  put(fs, "world_offset_mm", p.world_offset_mm.data(), 3);
  put(fs, "world_scale_mm", p.world_scale_mm.data(), 3);
  // Polynomial files stay as they were (no lens_model field), so that
  // readers older than the Brown lens still load them.
  const bool brown = p.cam[0].lens == DltLens::kBrown;
  if (brown)
    fs << "lens_model" << to_string(DltLens::kBrown);
  else
    fs << "lens_order" << p.cam[0].order;
  for (int v = 0; v < 2; ++v) {
    const std::string cam = "cam" + std::to_string(v + 1);
    put(fs, cam + "_dlt", p.cam[v].a);
    if (brown) {
      put(fs, cam + "_lens_k", p.cam[v].k);
    } else {
      put(fs, cam + "_df", p.cam[v].df.data(), int(p.cam[v].df.size()));
      put(fs, cam + "_dg", p.cam[v].dg.data(), int(p.cam[v].dg.size()));
    }
    put(fs, cam + "_pixel_offset_px", p.cam[v].pixel_offset_px.data(), 2);
    put(fs, cam + "_pixel_scale_px", p.cam[v].pixel_scale_px.data(), 2);
  }
  fs << "points" << p.points;
  put(fs, "rms_px", p.rms_px);
}

DltStereo parse_thesis_coefficients(const std::string &text,
                                    const std::string &source, int width,
                                    int height) {
  static const int kRow[15] = {6,  11, 10, 10, 2, 2, 11, 10,
                               10, 2,  2,  2,  2, 2, 1};
  std::istringstream in(text);
  std::vector<std::vector<double>> M(15);
  for (int i = 0; i < 15; ++i) {
    for (int j = 0; j < kRow[i]; ++j) {
      std::string tok;
      if (!(in >> tok))
        throw Error(source + ": row " + std::to_string(i) + ": expected " +
                    std::to_string(kRow[i]) + " numbers, file ends after " +
                    std::to_string(j));
      char *end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != 0 || !std::isfinite(v))
        throw Error(source + ": row " + std::to_string(i) + ": '" + tok +
                    "' is not a finite number");
      M[i].push_back(v);
    }
  }
  std::string extra;
  if (in >> extra)
    throw Error(source + ": row 14: unexpected data after the 83 numbers");
  DltStereo p;
  // Casting a double beyond int's range is undefined behaviour: row 0 is
  // ours (the thesis never reads it), so out-of-range values are refused.
  const auto is_size = [](double v) { return v > 0 && v == std::round(v); };
  if (M[0][0] > 65536 || M[0][1] > 65536)
    throw Error(source + ": row 0: image size out of range (1..65536 px)");
  if (M[0][2] > 2147483647.0)
    throw Error(source + ": row 0: point count out of range");
  p.image_width = is_size(M[0][0]) ? static_cast<int>(M[0][0]) : width;
  p.image_height = is_size(M[0][1]) ? static_cast<int>(M[0][1]) : height;
  p.points = M[0][2] > 0 ? static_cast<int>(M[0][2]) : 0;
  p.rms_px = {M[0][3], M[0][4]};
  for (int v = 0; v < 2; ++v) {
    const int r = 1 + 5 * v;
    DltCamera &c = p.cam[v];
    std::copy(M[r].begin(), M[r].end(), c.a.begin());
    c.df = M[r + 1];
    c.dg = M[r + 2];
    c.pixel_offset_px = {M[r + 3][0], M[r + 4][0]};
    c.pixel_scale_px = {M[r + 3][1], M[r + 4][1]};
  }
  for (int k = 0; k < 3; ++k) {
    p.world_offset_mm[k] = M[11 + k][0];
    p.world_scale_mm[k] = M[11 + k][1];
  }
  return p;
}

std::string thesis_coefficients_text(const DltStereo &p) {
  if (p.cam[0].lens != DltLens::kPolynomial ||
      p.cam[1].lens != DltLens::kPolynomial)
    throw Error("thesis coefficient file: lens_model: only the polynomial "
                "fits the 15-row layout (write .yml for the brown lens)");
  if (p.cam[0].order != 3 || p.cam[1].order != 3)
    throw Error("thesis coefficient file: lens_order: only the cubic (3) "
                "fits the 15-row layout");
  std::ostringstream o;
  o << std::setprecision(17);
  const auto row = [&o](const double *v, int n) {
    for (int i = 0; i < n; ++i)
      o << (i ? " " : "") << v[i];
    o << "\n";
  };
  const double r0[6] = {double(p.image_width), double(p.image_height),
                        double(p.points),      p.rms_px[0],
                        p.rms_px[1],           3};
  row(r0, 6);
  for (int v = 0; v < 2; ++v) {
    const DltCamera &c = p.cam[v];
    row(c.a.data(), 11);
    row(c.df.data(), 10);
    row(c.dg.data(), 10);
    const double fr[2] = {c.pixel_offset_px.x(), c.pixel_scale_px.x()};
    const double gr[2] = {c.pixel_offset_px.y(), c.pixel_scale_px.y()};
    row(fr, 2);
    row(gr, 2);
  }
  for (int k = 0; k < 3; ++k) {
    const double w[2] = {p.world_offset_mm[k], p.world_scale_mm[k]};
    row(w, 2);
  }
  const double rms =
      std::sqrt(0.5 * (p.rms_px[0] * p.rms_px[0] + p.rms_px[1] * p.rms_px[1]));
  row(&rms, 1);
  return o.str();
}

} // namespace poscom
