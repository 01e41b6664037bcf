#include "poscom/detect/detector.h"

#include "poscom/core/error.h"
#include "poscom/detect/camera_response.h"

namespace poscom {

const char *to_string(DetectorRejection r) {
  switch (r) {
  case DetectorRejection::kMissingEdge:
    return "missing-edge";
  case DetectorRejection::kBadGeometry:
    return "bad-geometry";
  case DetectorRejection::kHomographyResidual:
    return "homography-residual";
  case DetectorRejection::kPhotometric:
    return "photometric";
  case DetectorRejection::kRatioUnmatched:
    return "ratio-unmatched";
  case DetectorRejection::kSaturated:
    return "saturated";
  case DetectorRejection::kDuplicate:
    return "duplicate";
  case DetectorRejection::kOutsideImage:
    return "outside-image";
  }
  return "unknown";
}

Detector::Detector(Catalog catalog, DetectorOptions options)
    : catalog_(std::move(catalog)), options_(std::move(options)) {
  if (catalog_.empty())
    throw Error("detector: catalog: is empty");
  check_camera_response(options_.response);
  lut8_ = make_linear_lut(options_.response, 255);
  lut16_ = make_linear_lut(options_.response, 65535);
}

ViewDetections Detector::detect(const cv::Mat &image,
                                DetectorStats *stats) const {
  if (image.empty())
    throw Error("detector: image: is empty");
  if (image.type() != CV_8UC1 && image.type() != CV_16UC1)
    throw Error("detector: image: unsupported type (use CV_8UC1 or CV_16UC1)");
  ViewDetections out;
  out.image_width = image.cols;
  out.image_height = image.rows;
  if (stats)
    *stats = DetectorStats{};
  return out;
}

} // namespace poscom
