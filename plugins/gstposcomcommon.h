// Helpers shared by the POSCOM elements: enum types, file loading with
// user-facing errors, and the C++-exception boundary.
#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>

#include "poscom/core/catalog.h"
#include "poscom/stereo/stereo_model.h"

#include <memory>
#include <mutex>
#include <string>

G_BEGIN_DECLS
#define GST_TYPE_POSCOM_VIEW (gst_poscom_view_get_type())
GType gst_poscom_view_get_type(void);
G_END_DECLS

namespace poscom::gstelement {

/// The catalog at `path`, or the thesis default when the path is empty.
Catalog catalog_or_default(const char *path);

/// The stereo calibration at `path` (must be non-empty).
std::shared_ptr<const StereoModel> load_calibration(const char *path,
                                                    const char *property);

/// A string property value copied under the object lock ("" for NULL).
std::string locked_string(GstObject *obj, gchar *const *field);

/// Replace a string property under the object lock.
void set_locked_string(GstObject *obj, gchar **field, const GValue *value);

/// Rebuild the element's engine (detector, locator) after a property change
/// while running. `slot` is read and written under the object lock; a null
/// slot means stopped, so nothing is built. A bad value keeps the engine that
/// works and posts a warning naming `what`.
template <class Engine, class Build>
void rebuild_if_running(GstElement *el, std::mutex &rebuild,
                        std::shared_ptr<const Engine> &slot, Build build,
                        const char *what) {
  std::lock_guard<std::mutex> one_at_a_time(rebuild);
  GST_OBJECT_LOCK(el);
  const bool running = slot != nullptr;
  GST_OBJECT_UNLOCK(el);
  if (!running)
    return;
  try {
    auto fresh = build();
    GST_OBJECT_LOCK(el);
    if (slot) // not stopped meanwhile
      slot = std::move(fresh);
    GST_OBJECT_UNLOCK(el);
  } catch (const std::exception &e) {
    GST_ELEMENT_WARNING(el, RESOURCE, SETTINGS,
                        ("Kept the previous %s settings", what),
                        ("%s", e.what()));
  }
}

/// Writes the box of a region of interest, normalised to the frame, into a
/// "detection" parameter structure (x_min, y_min, x_max, y_max in 0..1, as
/// DL Streamer's readers expect).
void set_detection_box(GstStructure *detection, guint x, guint y, guint w,
                       guint h, int frame_width, int frame_height);

/// Answers a LATENCY query on the src pad of a transform that holds each
/// frame for up to `budget_ns`: upstream's latency plus the budget, so live
/// aggregators and synchronised sinks wait long enough. False when the
/// query is not one it answers (the caller chains up then).
bool answer_latency_query(GstBaseTransform *trans, GstPadDirection direction,
                          GstQuery *query, GstClockTime budget_ns,
                          gboolean *result);

} // namespace poscom::gstelement

/// Report a C++ exception at the element boundary as a GStreamer error the
/// user can act on (the poscom::Error message names file, field, problem).
#define POSCOM_ELEMENT_EXCEPTION(el, domain, code, what, e)                    \
  GST_ELEMENT_ERROR(el, domain, code, ("%s", what), ("%s", (e).what()))
