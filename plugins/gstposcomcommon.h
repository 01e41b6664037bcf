// Helpers shared by the POSCOM elements: enum types, file loading with
// user-facing errors, locked string properties, the passthrough output
// buffer, and the engine state with its start / stop / rebuild (where C++
// exceptions become element errors).
#pragma once

#include <gst/base/gstbasetransform.h>
#include <gst/gst.h>
#include <gst/poscom/poscom.h>
#include <gst/video/video.h>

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

/// The image size an element holds its stream to with the calibration of
/// `engine`: the calibration's own (calibrated_width x calibrated_height),
/// or, when the file gives none (0 x 0: OpenCV's stereo_calib files), the
/// first width x height asked about with this engine (the first caps or
/// frame). Kept on the element until its engine changes (a restart or a new
/// calibration), so later caps of another size are refused as for a file
/// that gives its size.
struct HeldSize {
  int width = 0, height = 0;
  /// True when taken from the stream, not from the file.
  bool from_stream = false;
  bool fits(int w, int h) const { return w == width && h == height; }
};
HeldSize held_image_size(GstElement *el,
                         const std::shared_ptr<const void> &engine,
                         int calibrated_width, int calibrated_height, int width,
                         int height);

/// For set_info of an element with a calibration file (`calibration`, ""
/// for none): TRUE when the caps' size fits the held size, else an element
/// error naming the file and both sizes, and FALSE.
gboolean caps_fit_calibration(GstElement *el,
                              const std::shared_ptr<const void> &engine,
                              int calibrated_width, int calibrated_height,
                              const std::string &calibration,
                              const GstVideoInfo *info);

/// A string property value copied under the object lock ("" for NULL).
std::string locked_string(GstObject *obj, gchar *const *field);

/// `s` as a string, `fallback` for NULL (the caller holds the lock that
/// guards `s`).
std::string str_or(const gchar *s, const char *fallback = "");

/// Replace a string property; the caller holds the object lock.
void replace_string(gchar **field, const GValue *value);

/// Replace a string property under the object lock.
void set_locked_string(GstObject *obj, gchar **field, const GValue *value);

/// Installs a read-only guint64 counter property (0 at start; `nick`:
/// the name when NULL).
void install_counter(GObjectClass *oc, guint id, const char *name,
                     const char *blurb, const char *nick = nullptr);

/// Passthrough elements still attach metas: the input when writable, else a
/// shallow copy (metadata writable, GstMemory shared). For
/// GstBaseTransformClass::prepare_output_buffer.
GstFlowReturn passthrough_output_buffer(GstBaseTransform *trans,
                                        GstBuffer *input, GstBuffer **outbuf);

/// The engine of an element (detector, locator, stereo model), built from
/// its properties at start and shared with each buffer: `engine` is read
/// and written under the object lock, null while stopped; `rebuild` makes
/// rebuilds after property changes one at a time.
template <class Engine> struct EngineState {
  std::shared_ptr<const Engine> engine;
  /// One rebuild at a time: settings are read inside it, so the last
  /// property set from any thread is the one that ends up in use.
  std::mutex rebuild;

  /// The engine for one buffer (null when stopped).
  std::shared_ptr<const Engine> current(GstObject *obj) {
    GST_OBJECT_LOCK(obj);
    std::shared_ptr<const Engine> e = engine;
    GST_OBJECT_UNLOCK(obj);
    return e;
  }

  /// READY -> PAUSED: the engine `build()` makes; `on_start()` runs under
  /// the object lock with it (counters back to 0). A C++ exception fails
  /// the state change with an element error "Could not set up the <what>"
  /// and `hint` (which properties to check).
  template <class Build, class OnStart>
  gboolean start(GstElement *el, Build build, OnStart on_start,
                 const char *what, const char *hint) {
    try {
      std::shared_ptr<const Engine> fresh = build();
      GST_OBJECT_LOCK(el);
      engine = std::move(fresh);
      on_start();
      GST_OBJECT_UNLOCK(el);
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR(el, RESOURCE, OPEN_READ,
                        ("Could not set up the %s: %s", what, e.what()),
                        ("%s", hint));
      return FALSE;
    }
    return TRUE;
  }

  /// PAUSED -> READY: the engine goes.
  void stop(GstObject *obj) {
    GST_OBJECT_LOCK(obj);
    engine.reset();
    GST_OBJECT_UNLOCK(obj);
  }

  /// Rebuild after a property change while running (a null engine means
  /// stopped: nothing is built). A bad value keeps the engine that works
  /// and posts a warning naming `what`.
  template <class Build>
  void rebuild_if_running(GstElement *el, Build build, const char *what) {
    std::lock_guard<std::mutex> one_at_a_time(rebuild);
    GST_OBJECT_LOCK(el);
    const bool running = engine != nullptr;
    GST_OBJECT_UNLOCK(el);
    if (!running)
      return;
    try {
      auto fresh = build();
      GST_OBJECT_LOCK(el);
      if (engine) // not stopped meanwhile
        engine = std::move(fresh);
      GST_OBJECT_UNLOCK(el);
    } catch (const std::exception &e) {
      GST_ELEMENT_WARNING(el, RESOURCE, SETTINGS,
                          ("Kept the previous %s settings", what),
                          ("%s", e.what()));
    }
  }
};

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
