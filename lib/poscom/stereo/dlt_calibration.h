// Calibration of the thesis DLT model (5.1): the staged solution of the
// thesis (linear DLT on normalised data, residuals, lens polynomial fitted
// to them, corrected pixels, second pass), then a joint Levenberg-Marquardt
// refinement of every parameter of each camera on the reprojection error.
//
// Gauge: the constant and linear terms of the lens polynomial duplicate the
// DLT's own affine freedom, so before refinement they are folded into the
// DLT (exactly) and held at zero; only degree >= 2 terms are refined.
//
// With a Brown lens (CalibrationOptions::dlt_lens) the pixel normalisation
// is moved to the first linear DLT's principal point and focal lengths, the
// staged passes fit k1 k2 p1 p2 k3 linearly instead of the polynomial, and
// the refinement takes the 11 + 5 parameters (no gauge to fix).
#pragma once

#include "poscom/stereo/calibration_report.h"
#include "poscom/stereo/correspondences.h"
#include "poscom/stereo/dlt_model.h"

namespace poscom {

struct DltCalibration {
  DltStereo params;
  CalibrationReport report;
};

/// Needs >= 12 non-coplanar points (more than 11 DLT + 14 lens parameters
/// per camera for the refinement: >= 30 recommended). Throws poscom::Error
/// naming `source` on bad input.
DltCalibration calibrate_dlt(const std::vector<Correspondence> &c,
                             const CalibrationOptions &opts,
                             const std::string &source = "correspondences");

/// The thesis's linear step: a(0..10) from normalised world points and
/// (corrected) normalised pixels by least squares.
std::array<double, 11> solve_linear_dlt(const std::vector<Eigen::Vector3d> &Xn,
                                        const std::vector<Eigen::Vector2d> &fn);

} // namespace poscom
