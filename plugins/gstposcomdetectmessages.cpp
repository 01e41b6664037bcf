#include "gstposcomdetectmessages.h"

#include "gstposcomdetectengine.h"

#include <cmath>

GST_DEBUG_CATEGORY_EXTERN(gst_poscom_detect_debug);
#define GST_CAT_DEFAULT gst_poscom_detect_debug

namespace poscom::gstelement {

// The response estimate as properties, and a poscom-response element
// message when it is first fixed and whenever it moves (0.01 in gamma or
// 1 DN of black level): the application sees what the camera does.
void note_response(GstPoscomDetect *self,
                   const poscom::ResponseTracker &tracker) {
  const poscom::CameraResponse &r = tracker.current();
  GST_OBJECT_LOCK(self);
  const bool was = self->response_established;
  const bool moved =
      std::abs(r.gamma - self->estimated_gamma) >= 0.01 ||
      std::abs(r.black_level_dn - self->estimated_black_level) >= 1.0;
  const bool post = tracker.established() && (!was || moved);
  self->response_established = tracker.established();
  if (post || !tracker.established()) {
    self->estimated_gamma = r.gamma;
    self->estimated_black_level = r.black_level_dn;
  }
  GST_OBJECT_UNLOCK(self);
  if (!post)
    return;
  GST_INFO_OBJECT(self, "camera response: gamma %.3f, black level %.1f DN",
                  r.gamma, r.black_level_dn);
  gst_element_post_message(
      GST_ELEMENT(self),
      gst_message_new_element(
          GST_OBJECT(self),
          gst_structure_new("poscom-response", "gamma", G_TYPE_DOUBLE, r.gamma,
                            "black-level", G_TYPE_DOUBLE, r.black_level_dn,
                            "frames", G_TYPE_INT, tracker.frames_used(),
                            nullptr)));
}

// Targets lost to a clipped white card say what to change, at most every
// 5 s (a warning per frame would flood the bus at 60 fps); the counts of
// every frame are in its message and the counters.
static constexpr gint64 kExposureWarningPeriodUs = 5 * G_USEC_PER_SEC;

void warn_exposure(GstPoscomDetect *self, const poscom::DetectorStats &stats) {
  if (stats.saturated_targets == 0)
    return;
  const gint64 now = g_get_monotonic_time();
  gint64 &last = self->state->last_exposure_warning_us;
  if (last != 0 && now - last < kExposureWarningPeriodUs)
    return;
  last = now;
  GST_ELEMENT_WARNING(self, STREAM, FAILED,
                      ("%d target%s saturated: lower exposure or gain",
                       stats.saturated_targets,
                       stats.saturated_targets == 1 ? "" : "s"),
                      ("the white card clips, so its brightness ratio "
                       "cannot name it (%d found and named)",
                       stats.targets));
}

// Without a calibration the detector gives each target whose edges the
// lens bends its own radial term (vertices 0.015 px off on k1 +-0.25
// against 0.005 px with the lens known). Said once per start, when the
// lens is plainly there: a lens with k1 up to +-0.25 bends 60 % of the
// targets; a straight one 1 % by chance (recall classes of test_recall).
static constexpr guint64 kLensHintMinCurved = 10;

void hint_lens(GstPoscomDetect *self, const poscom::DetectorStats &stats,
               const poscom::ViewDetections &dets) {
  LensHint &st = self->state->lens_hint;
  // curved_targets counts the unnamed targets too.
  st.targets += guint64(stats.targets) + dets.unidentified.size();
  st.curved += guint64(stats.curved_targets);
  if (st.posted || st.curved < kLensHintMinCurved || 4 * st.curved < st.targets)
    return;
  st.posted = true;
  GST_ELEMENT_WARNING(
      self, STREAM, FAILED,
      ("%" G_GUINT64_FORMAT " of %" G_GUINT64_FORMAT
       " targets on edges the lens bends: set calibration= to correct the "
       "lens exactly",
       st.curved, st.targets),
      ("with no calibration each such target is refined with its own radial "
       "lens term, about 3x less accurate than with the lens known"));
}

} // namespace poscom::gstelement
