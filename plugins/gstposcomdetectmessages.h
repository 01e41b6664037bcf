// What poscomdetect tells the application about its frames besides the
// per-frame poscom-detections message: the camera response as it is
// estimated, and warnings that say what to change (exposure, calibration).
#pragma once

#include "gstposcomdetect.h"
#include "poscom/detect/auto_response.h"
#include "poscom/detect/detector.h"

namespace poscom::gstelement {

/// The response estimate into the element's properties, and a
/// poscom-response element message when it is first fixed or moves.
void note_response(GstPoscomDetect *self,
                   const poscom::ResponseTracker &tracker);

/// "N targets saturated: lower exposure or gain", at most every 5 s.
void warn_exposure(GstPoscomDetect *self, const poscom::DetectorStats &stats);

/// "... targets on edges the lens bends: set calibration=", once per start.
void hint_lens(GstPoscomDetect *self, const poscom::DetectorStats &stats,
               const poscom::ViewDetections &dets);

} // namespace poscom::gstelement
