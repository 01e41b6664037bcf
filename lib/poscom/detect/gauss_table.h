// Phi and phi of the standard normal, tabulated for the edge model fit
// (edge_fit.cpp) and its radial probe (edge_fit_probe.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace poscom {

constexpr double kInvSqrt2Pi = 0.3989422804014327;

// Phi(u) and phi(u) tabulated on [-kTableRange, kTableRange], linearly
// interpolated (error below 2e-6, against pixel noise of 4e-3): erfc and
// exp per pixel and iteration were most of the fit's time.
constexpr double kTableRange = 6.0;
constexpr int kTableSteps = 64; // per unit of u
struct GaussTables {
  // Per step: Phi and phi at its start and their rises over it, side by
  // side (one cache line per lookup).
  struct Entry {
    double Phi, dPhi, phi, dphi;
  };
  std::vector<Entry> e;
  GaussTables() {
    const int n = static_cast<int>(2 * kTableRange * kTableSteps) + 2;
    std::vector<double> Phi(n), phi(n);
    for (int i = 0; i < n; ++i) {
      const double u = -kTableRange + static_cast<double>(i) / kTableSteps;
      Phi[i] = 0.5 * std::erfc(-u * M_SQRT1_2);
      phi[i] = kInvSqrt2Pi * std::exp(-0.5 * u * u);
    }
    e.resize(n);
    for (int i = 0; i + 1 < n; ++i)
      e[i] = {Phi[i], Phi[i + 1] - Phi[i], phi[i], phi[i + 1] - phi[i]};
    e[n - 1] = {Phi[n - 1], 0, phi[n - 1], 0};
  }
  void at(double u, double &Phi_u, double &phi_u) const {
    const double x =
        (std::min(std::max(u, -kTableRange), kTableRange) + kTableRange) *
        kTableSteps;
    const int i = static_cast<int>(x);
    const double f = x - i;
    const Entry &t = e[i];
    Phi_u = t.Phi + f * t.dPhi;
    phi_u = t.phi + f * t.dphi;
  }
};
inline const GaussTables &gauss() {
  static const GaussTables t;
  return t;
}

} // namespace poscom
