#include "poscom/detect/camera_response.h"

#include "poscom/core/error.h"

#include <algorithm>
#include <cmath>

namespace poscom {

void check_camera_response(const CameraResponse &r) {
  if (!(std::isfinite(r.gamma) && r.gamma > 0.05 && r.gamma < 20))
    throw Error("detector options: response.gamma: must be in (0.05, 20)");
  if (!(std::isfinite(r.black_level_dn) && r.black_level_dn >= 0))
    throw Error("detector options: response.black_level_dn: must be >= 0");
  if (!(std::isfinite(r.white_level_dn) && r.white_level_dn >= 0))
    throw Error("detector options: response.white_level_dn: must be >= 0");
  if (r.white_level_dn > 0 && r.white_level_dn <= r.black_level_dn)
    throw Error("detector options: response.white_level_dn: must be above "
                "the black level");
}

std::vector<float> make_linear_lut(const CameraResponse &r, int max_value) {
  const double white = r.white_level_dn > 0 ? r.white_level_dn : max_value;
  const double span = white - r.black_level_dn;
  std::vector<float> lut(static_cast<size_t>(max_value) + 1, 0.0f);
  if (!(span > 0)) // black level above this type's full scale: all dark
    return lut;
  const double inv_gamma = 1.0 / r.gamma;
  for (int v = 0; v <= max_value; ++v) {
    const double t = std::clamp((v - r.black_level_dn) / span, 0.0, 1.0);
    lut[v] = static_cast<float>(std::pow(t, inv_gamma));
  }
  return lut;
}

} // namespace poscom
