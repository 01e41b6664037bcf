#include "poscom/detect/edge_fit_probe.h"

#include "poscom/detect/gauss_table.h"

#include <Eigen/Dense>
#include <cmath>

namespace poscom {
namespace {

constexpr double kProbeReach = 3.0;

} // namespace

// The radial probe's share (EdgeFitStats::radial_*) at the fitted x: each
// pixel's model slope along the probe's displacement, its cross terms with
// the line's parameters eliminated through A (the last normal equations).
// The displacement is taken at the pixel's foot on the line, less its
// straight part a + b t (which the line's offset and angle take up): the
// whole displacement is ~100 px per unit lambda against under 1 px bend,
// and A, from the iteration before the last step, does not cancel it to
// that precision.
void probe_radial(const EdgeFitRadialProbe &probe, const Eigen::Vector2d &p0,
                  const Eigen::Vector2d &n0, const Eigen::Vector2d &m0,
                  const Eigen::VectorXd &x, const Eigen::MatrixXd &A,
                  const std::vector<int> &first, const double *qn,
                  const double *qm, const double *val, double scale,
                  double tukey, EdgeFitStats &st) {
  const GaussTables &G = gauss();
  const int P = static_cast<int>(x.size()), chunks = (P - 3) / 2;
  const double ct = std::cos(x[0]), sn = std::sin(x[0]), c = x[1],
               inv_s = 1 / x[2], inv_c = 1 / (tukey * scale);
  const Eigen::Vector2d n = ct * n0 + sn * m0;
  // At the foot p0 + t m0: k |a + t m0|^2 n.(a + t m0), a = p0 - centre,
  // a cubic in t.
  const Eigen::Vector2d a = p0 - probe.centre_px;
  const double a2 = a.squaredNorm(), am = 2 * a.dot(m0), na = n.dot(a),
               nm = n.dot(m0);
  auto displacement = [&](int i) {
    const double t = qm[i];
    return probe.k * (a2 + t * (am + t)) * (na + t * nm);
  };
  double S = 0, St = 0, Stt = 0, Sg = 0, Sgt = 0;
  for (int i = 0; i < first[chunks]; ++i) {
    const double g = displacement(i);
    S += 1;
    St += qm[i];
    Stt += qm[i] * qm[i];
    Sg += g;
    Sgt += g * qm[i];
  }
  const double det = S * Stt - St * St;
  if (!(det > 0))
    return;
  const double ga = (Stt * Sg - St * Sgt) / det, gb = (S * Sgt - St * Sg) / det;
  // The elimination by blocks, as in end_sigma: each stretch's levels
  // touch only the shared parameters, so they are eliminated stretch by
  // stretch (2x2), then the shared three (3x3); no P x P factorisation.
  Eigen::Vector3d cross_shared = Eigen::Vector3d::Zero();
  Eigen::Matrix3d shared = A.topLeftCorner<3, 3>();
  double info = 0, grad = 0;
  for (int k = 0; k < chunks; ++k) {
    const int il = 3 + 2 * k;
    const double lo = x[il], step = x[il + 1] - lo;
    Eigen::Vector2d cross_levels = Eigen::Vector2d::Zero();
    for (int i = first[k]; i < first[k + 1]; ++i) {
      const double u = (ct * qn[i] + sn * qm[i] - c) * inv_s;
      // Beyond 3 blur widths the model's slope, and with it the pixel's
      // share, is under 0.5 % of the edge's: a third of the band's pixels.
      if (std::abs(u) > kProbeReach)
        continue;
      double Phi, phi;
      G.at(u, Phi, phi);
      const double r_i = val[i] - (lo + step * Phi), r = r_i * inv_c;
      if (std::abs(r) >= 1)
        continue;
      const double w = (1 - r * r) * (1 - r * r);
      const double slope = step * phi * inv_s;
      const double j_lambda = slope * (displacement(i) - ga - gb * qm[i]);
      const double wj = w * j_lambda;
      info += wj * j_lambda;
      grad += wj * r_i;
      cross_shared[0] += wj * slope * (ct * qm[i] - sn * qn[i]);
      cross_shared[1] -= wj * slope;
      cross_shared[2] -= wj * slope * u;
      cross_levels[0] += wj * (1 - Phi);
      cross_levels[1] += wj * Phi;
    }
    const Eigen::Matrix2d L = A.block<2, 2>(il, il);
    if (!(std::abs(L.determinant()) > 1e-12 * L.squaredNorm()))
      return;
    const Eigen::Matrix2d L_inv = L.inverse();
    const Eigen::Matrix<double, 3, 2> C = A.block<3, 2>(0, il);
    info -= cross_levels.dot(L_inv * cross_levels);
    cross_shared -= C * (L_inv * cross_levels);
    shared -= C * L_inv * C.transpose();
  }
  const Eigen::Vector3d y = shared.ldlt().solve(cross_shared);
  const double schur = info - cross_shared.dot(y);
  if (!(schur > 0) || !y.allFinite())
    return;
  st.radial_information = schur / (scale * scale);
  st.radial_gradient = grad / (scale * scale);
}

} // namespace poscom
