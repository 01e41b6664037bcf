#include "poscom/cell/motion_check.h"

#include "poscom/cell/rotation.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

namespace poscom {

MotionSpread motion_spread(const std::vector<Station> &st) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  int n = 0;
  for (size_t i = 0; i < st.size(); ++i)
    for (size_t j = i + 1; j < st.size(); ++j, ++n) {
      const Eigen::Vector3d w = rotation_log(
          (st[i].T_base_flange.inverse() * st[j].T_base_flange).linear());
      S += w * w.transpose();
    }
  MotionSpread m;
  if (n == 0)
    return m;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S / n);
  for (int k = 0; k < 3; ++k) { // eigenvalues ascend: reverse
    m.rms_deg[k] =
        std::sqrt(std::max(0.0, es.eigenvalues()[2 - k])) * 180 / M_PI;
    m.axes_flange.col(k) = es.eigenvectors().col(2 - k);
  }
  return m;
}

std::string motion_problem(const std::vector<Station> &st,
                           const MotionCheckOptions &o) {
  char msg[512];
  if (int(st.size()) < o.min_stations) {
    std::snprintf(msg, sizeof msg,
                  "too few stations: %zu, at least %d needed (better 20, "
                  "tilted 20-35 deg about different axes)",
                  st.size(), o.min_stations);
    return msg;
  }
  const MotionSpread m = motion_spread(st);
  if (m.rms_deg[0] < o.min_second_axis_deg) {
    std::snprintf(msg, sizeof msg,
                  "the flange hardly rotates between stations (%.2f deg rms): "
                  "tilt it by 20-35 deg about at least two different axes",
                  m.rms_deg[0]);
    return msg;
  }
  if (m.rms_deg[1] < o.min_second_axis_deg) {
    const Eigen::Vector3d a = m.axes_flange.col(0);
    std::snprintf(
        msg, sizeof msg,
        "all rotations between stations are about one axis (flange frame "
        "%.2f %.2f %.2f, %.1f deg rms); about any other axis only %.2f deg "
        "rms, at least %.1f needed: add stations tilted about an axis "
        "perpendicular to it (the translation along it is otherwise unknown)",
        a.x(), a.y(), a.z(), m.rms_deg[0], m.rms_deg[1], o.min_second_axis_deg);
    return msg;
  }
  return "";
}

} // namespace poscom
