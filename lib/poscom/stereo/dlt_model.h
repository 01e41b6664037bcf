// The thesis camera model (5.1, appendix C): per camera 11 DLT parameters
// a(0..10) mapping the normalised world point to the corrected, normalised
// pixel (eq. 5.1, 5.3), and a cubic polynomial correction applied to the
// measured, normalised pixel: F = f + Df(f, g), G = g + Dg(f, g) (eq. 5.2,
// 5.4). Terms in appendix C's order: 1, f, g, f^2, fg, g^2, f^3, f^2 g,
// f g^2, g^3. Normalisations as appendix C: f_n = (f_px - offset) / scale
// per camera axis; world x = x_n * scale + offset per axis. Reference frame
// of all results: the calibration's world (mm).
//
// Instead of the polynomial a camera may carry a Brown lens (`lens_model:
// brown`), OpenCV's k1 k2 p1 p2 k3 about the principal point: measured
// normalised pixel = brown(corrected one), with the pixel normalisation
// offset/scale at the DLT's principal point/focal lengths, so that the
// normalised pixel is the pinhole's normalised image coordinate. 5 lens
// parameters instead of the cubic's 14 free ones; the form of the rendered
// cameras' lens (and of most real ones).
//
// FileStorage fields (`model: dlt`):
//   image_width, image_height
//   world_offset_mm, world_scale_mm            (3 each: x, y, z)
//   lens_model (optional, default polynomial): polynomial | brown
//   lens_order (optional, default 3: the thesis's cubic; higher orders use
//               the same term pattern: for degree n = 0..order, f^(n-j) g^j,
//               j = 0..n, i.e. (order+1)(order+2)/2 terms)
//   cam1_dlt (11: a0..a10), cam1_df, cam1_dg   ((order+1)(order+2)/2 each;
//                                              polynomial only)
//   cam1_lens_k                                (5: k1 k2 p1 p2 k3; brown only)
//   cam1_pixel_offset_px, cam1_pixel_scale_px  (2 each: f, g)
//   cam2_... likewise.
//
// Thesis coefficient text file (cmmcoefs.txt; whitespace-separated numbers,
// read row by row as get_coeficients() does):
//   row 0 (6):  the thesis never reads it; we define it as [image_width,
//               image_height, points, rms_cam1_px, rms_cam2_px, order=3].
//               On import width/height are taken from it when they are
//               positive integers, else from the caller (768x494 default).
//   rows 1-5:   camera 1: DLT a0..a10; df (10); dg (10); f offset, scale;
//               g offset, scale.
//   rows 6-10:  camera 2 likewise.
//   rows 11-13: world x, y, z: offset, scale.
//   row 14 (1): not read by the thesis either; we write the overall RMS
//               (px) and ignore it on import.
// Pixels in the file are taken to be in the OpenCV convention (the
// per-axis offset absorbs any other origin of the frame buffer).
// Camera 2 uses its own denominators a8..a10 (M[6][8..10]), not appendix
// C's slip M[1][8..10].
#pragma once

#include "poscom/stereo/stereo_model.h"

#include <array>
#include <opencv2/core/persistence.hpp>
#include <vector>

namespace poscom {

enum class DltLens {
  kPolynomial, ///< the thesis's correction polynomial (eq. 5.2, 5.4)
  kBrown,      ///< OpenCV's k1 k2 p1 p2 k3, measured = brown(corrected)
};

struct DltCamera {
  /// a(0..10) of eq. 5.1/5.3 (normalised world -> corrected normalised px).
  std::array<double, 11> a{};
  DltLens lens = DltLens::kPolynomial;
  /// Brown lens (lens == kBrown): k1 k2 p1 p2 k3 on normalised pixels.
  std::array<double, 5> k{};
  /// Polynomial order of the correction (thesis: 3).
  int order = 3;
  /// Correction polynomials of eq. 5.2/5.4 (normalised px), term_count().
  std::vector<double> df = std::vector<double>(10, 0.0);
  std::vector<double> dg = std::vector<double>(10, 0.0);
  /// f_n = (f_px - pixel_offset.x) / pixel_scale.x; likewise g.
  Eigen::Vector2d pixel_offset_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d pixel_scale_px = Eigen::Vector2d::Ones();

  static constexpr int kMaxOrder = 7;
  static constexpr int kMaxTerms = (kMaxOrder + 1) * (kMaxOrder + 2) / 2;
  static int term_count(int order) { return (order + 1) * (order + 2) / 2; }
  /// The same into caller buffers (term_count(order) each), no allocation.
  static void terms_into(int order, double f, double g, double *t,
                         double *d_f = nullptr, double *d_g = nullptr);
  /// The polynomial terms at a normalised pixel, and optionally their
  /// derivatives in f and g.
  static std::vector<double> terms(int order, double f, double g,
                                   std::vector<double> *d_f = nullptr,
                                   std::vector<double> *d_g = nullptr);
  /// Set the order and zero the coefficients.
  void set_order(int order);
  /// Brown lens: corrected normalised (F, G) -> measured normalised.
  Eigen::Vector2d brown(const Eigen::Vector2d &FG) const;
  /// Measured normalised pixel -> corrected (F, G) (Brown: by Newton; NaN
  /// where it does not converge).
  Eigen::Vector2d correct(const Eigen::Vector2d &fg) const;
  /// Corrected (F, G) -> measured normalised pixel (polynomial: by Newton);
  /// nullopt when it does not converge (far outside the calibrated field).
  std::optional<Eigen::Vector2d> uncorrect(const Eigen::Vector2d &FG) const;
  /// Normalised world point -> corrected normalised pixel (eq. 5.1, 5.3);
  /// nullopt on a zero denominator.
  std::optional<Eigen::Vector2d> dlt(const Eigen::Vector3d &Xn) const;
  /// 3x3 pixel normalisation N: ideal pixel = N * (F, G, 1).
  Eigen::Matrix3d pixel_denormalisation() const;
};

struct DltStereo {
  int image_width = 0;
  int image_height = 0;
  std::array<DltCamera, 2> cam;
  /// x_world = x_n * world_scale_mm + world_offset_mm, per axis.
  Eigen::Vector3d world_offset_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d world_scale_mm = Eigen::Vector3d::Ones();
  /// Calibration figures kept in the thesis file's rows 0 and 14.
  int points = 0;
  std::array<double, 2> rms_px{0.0, 0.0};

  Eigen::Vector3d normalise_world(const Eigen::Vector3d &X) const {
    return (X - world_offset_mm).cwiseQuotient(world_scale_mm);
  }
  /// 4x4 W: normalised world (homogeneous) = W * world (homogeneous).
  Eigen::Matrix4d world_normalisation() const;
};

class DltStereoModel : public StereoModel {
public:
  /// Validates (finite, non-zero scales, each camera's DLT of full rank);
  /// throws poscom::Error naming `source`.
  explicit DltStereoModel(DltStereo params,
                          const std::string &source = "dlt model");

  std::string model_name() const override { return "dlt"; }
  int image_width() const override { return p_.image_width; }
  int image_height() const override { return p_.image_height; }
  std::string reference_frame() const override { return "world"; }
  std::optional<Eigen::Vector2d>
  project(int view, const Eigen::Vector3d &X) const override;
  std::optional<Eigen::Vector2d>
  undistort(int view, const Eigen::Vector2d &px) const override;
  std::optional<Eigen::Vector2d>
  distort(int view, const Eigen::Vector2d &ideal_px) const override;
  Eigen::Matrix<double, 3, 4> projection_matrix(int view) const override {
    return P_[view];
  }
  Eigen::Isometry3d reference_from_left() const override {
    return world_from_left_;
  }

  const DltStereo &params() const { return p_; }

private:
  DltStereo p_;
  std::array<Eigen::Matrix<double, 3, 4>, 2> P_;
  std::array<double, 2> depth_sign_{1.0, 1.0};
  Eigen::Isometry3d world_from_left_ = Eigen::Isometry3d::Identity();
};

/// 3x4 matrix of a camera's DLT on normalised world coordinates.
Eigen::Matrix<double, 3, 4> dlt_matrix(const DltCamera &c);
/// Inverse: a 3x4 projection (normalised world -> normalised px), scaled
/// so that its [2][3] entry is 1.
std::array<double, 11> dlt_parameters(const Eigen::Matrix<double, 3, 4> &P);

DltStereo read_dlt_stereo(const cv::FileStorage &fs, const std::string &source);
void write_dlt_stereo(cv::FileStorage &fs, const DltStereo &p);
/// Thesis coefficient text (layout above). `width`/`height` are used when
/// row 0 does not give a positive image size.
/// lens_model field text: "polynomial" | "brown".
const char *to_string(DltLens lens);
DltStereo parse_thesis_coefficients(const std::string &text,
                                    const std::string &source, int width = 768,
                                    int height = 494);
std::string thesis_coefficients_text(const DltStereo &p);

} // namespace poscom
