// Helpers shared by the POSCOM elements: enum types, file loading with
// user-facing errors, and the C++-exception boundary.
#pragma once

#include <gst/gst.h>
#include <gst/poscom/poscom.h>

#include "poscom/core/catalog.h"
#include "poscom/stereo/stereo_model.h"

#include <memory>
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

} // namespace poscom::gstelement

/// Report a C++ exception at the element boundary as a GStreamer error the
/// user can act on (the poscom::Error message names file, field, problem).
#define POSCOM_ELEMENT_EXCEPTION(el, domain, code, what, e)                    \
  GST_ELEMENT_ERROR(el, domain, code, ("%s", what), ("%s", (e).what()))
