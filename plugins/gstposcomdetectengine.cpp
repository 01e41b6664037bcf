#include "gstposcomdetectengine.h"

#include "gstposcomdetectframe.h"
#include "poscom/detect/response_file.h"
#include "poscom/stereo/pinhole_model.h"

#include <optional>

namespace poscom::gstelement {

// Detector from the current properties; throws poscom::Error naming the
// file and the problem.
std::shared_ptr<const DetectEngine> build_detector(GstPoscomDetect *self) {
  const std::string catalog_path =
      locked_string(GST_OBJECT(self), &self->catalog);
  const std::string calib_path =
      locked_string(GST_OBJECT(self), &self->calibration);
  const std::string response_path =
      locked_string(GST_OBJECT(self), &self->response_file);
  const std::optional<poscom::ResponseFile> response_file =
      response_path.empty()
          ? std::nullopt
          : std::optional(poscom::load_response_file(response_path));
  poscom::DetectorOptions opts;
  GST_OBJECT_LOCK(self);
  opts.response.gamma = self->gamma;
  opts.response.black_level_dn = self->black_level;
  opts.response.white_level_dn = self->white_level;
  if (response_file)
    opts.response = response_file->response;
  opts.scan_spacing_px = self->scan_spacing;
  opts.min_gradient = self->min_gradient;
  opts.threads = self->threads;
  const bool automatic = self->response == GST_POSCOM_RESPONSE_AUTO;
  std::optional<poscom::TrackerOptions> tracking;
  if (self->tracking) {
    tracking.emplace();
    tracking->full_scan_period = self->full_scan_period;
  }
  if (self->state->limited_range)
    opts.response = limited_range_response(opts.response);
  const int view = self->view == GST_POSCOM_VIEW_RIGHT ? 1 : 0;
  GST_OBJECT_UNLOCK(self);
  if (!calib_path.empty()) {
    auto model = load_calibration(calib_path.c_str(), "calibration");
    // Pinhole: the detector's own inline distortion (its fast path); any
    // other model (the thesis DLT) through the model's lens correction.
    if (auto *pinhole =
            dynamic_cast<const poscom::PinholeStereoModel *>(model.get()))
      opts.camera = pinhole->camera(view);
    else
      opts.lens = poscom::edge_lens(model, view);
  }
  auto engine = std::make_shared<DetectEngine>();
  const poscom::Catalog catalog = catalog_or_default(catalog_path.c_str());
  engine->fixed = std::make_shared<const poscom::Detector>(catalog, opts);
  if (automatic) {
    engine->automatic =
        std::make_unique<poscom::AutoResponseDetector>(catalog, opts);
    engine->automatic->set_tracking(tracking);
  } else if (tracking) {
    engine->tracker =
        std::make_unique<poscom::Tracker>(engine->fixed, *tracking);
  }
  return engine;
}

// Tracked (tracking=true, and with response=auto once the response is
// established) or in full.
FrameResult detect_frame(const DetectEngine &det, const cv::Mat &image,
                         bool reset) {
  FrameResult r;
  const auto tracked = [&r](const poscom::TrackerStats &ts) {
    r.full_scan = poscom::to_string(ts.full_scan);
    r.tracked_only = ts.full_scan == poscom::TrackerStats::FullScan::kNone;
    r.stats.total_ms = ts.total_ms;
  };
  if (det.automatic) {
    if (reset)
      det.automatic->reset_tracks();
    poscom::AutoResponseStats as;
    r.detections = det.automatic->detect(image, &r.stats, &as);
    if (as.tracked)
      tracked(as.tracking);
  } else if (det.tracker) {
    if (reset)
      det.tracker->reset();
    poscom::TrackerStats ts;
    r.detections = det.tracker->track(image, &ts);
    r.stats = ts.detector;
    tracked(ts);
  } else {
    r.detections = det.fixed->detect(image, &r.stats);
  }
  return r;
}

} // namespace poscom::gstelement
