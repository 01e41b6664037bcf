#include "poscom/detect/crop_lens.h"

#include "poscom/detect/fit_coordinates.h"

namespace poscom {

CropLens::CropLens(const DetectorOptions &frame, int frame_width,
                   int frame_height)
    : width_(frame_width), height_(frame_height) {
  frame_.camera = frame.camera;
  frame_.lens = frame.lens;
}

// The same mapping as the fine search's for a full frame
// (fine_search.cpp, place_edge_point), at the frame position.
std::optional<Eigen::Vector2d>
CropLens::raw_to_fit(const Eigen::Vector2d &raw_px) const {
  const Eigen::Vector2d o(origin_.x, origin_.y);
  const Eigen::Vector2d p = raw_px + o;
  if (!frame_.camera) {
    if (!frame_.lens)
      return raw_px;
    const auto fit = frame_.lens->raw_to_fit(p);
    if (!fit)
      return std::nullopt;
    return *fit - o;
  }
  const auto xn = frame_.camera->pixel_to_normalized(p);
  if (!xn)
    return std::nullopt;
  return frame_.camera->normalized_to_ideal_pixel(*xn) - o;
}

std::optional<Eigen::Vector2d>
CropLens::fit_to_raw(const Eigen::Vector2d &fit_px) const {
  const Eigen::Vector2d o(origin_.x, origin_.y);
  return poscom::fit_to_raw(frame_, fit_px + o) - o;
}

} // namespace poscom
