// The edge model fit's probe of a radial lens term (radial_term.h): one
// Gauss-Newton step in lambda from the converged straight fit of a line.
#pragma once

#include "poscom/detect/edge_fit.h"

#include <Eigen/Core>
#include <vector>

namespace poscom {

/// The line's share of lambda's normal equation (EdgeFitStats::radial_*)
/// at the fitted parameters x (angle, offset, blur, levels per stretch),
/// from the last normal equations A and the pixels by stretch (first[k] ..
/// first[k + 1]; qn, qm from p0 along n0, m0), Tukey weights of constant
/// tukey * scale.
void probe_radial(const EdgeFitRadialProbe &probe, const Eigen::Vector2d &p0,
                  const Eigen::Vector2d &n0, const Eigen::Vector2d &m0,
                  const Eigen::VectorXd &x, const Eigen::MatrixXd &A,
                  const std::vector<int> &first, const double *qn,
                  const double *qm, const double *val, double scale,
                  double tukey, EdgeFitStats &st);

} // namespace poscom
