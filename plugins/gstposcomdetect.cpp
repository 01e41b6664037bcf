/**
 * SECTION:element-poscomdetect
 * @title: poscomdetect
 *
 * Finds the two-stripe POSCOM targets in one camera view, names them by
 * their brightness ratio (thesis 4.3) and attaches a #GstPoscomDetectionMeta
 * plus one #GstVideoRegionOfInterestMeta per target (roi type
 * "poscom-target", param structure "poscom-target"). The frame is passed
 * through untouched and uncopied. The luma is read in place, no
 * videoconvert needed: GRAY8, GRAY16_LE, the Y plane of I420 / NV12 and the
 * Y bytes of packed YUY2 / UYVY (a two-byte pixel step). Limited-range caps
 * (colorimetry range 16-235, the default of YUV caps) are honoured: the
 * camera response's black and white levels are mapped onto 16-235, so the
 * ratios equal those of full-range luma. RGB / BGR cameras go through
 * `videoconvert ! video/x-raw,format=GRAY8`. MJPEG cameras: `jpegdec` gives
 * I420 (full range), read directly.
 *
 * The camera response is estimated from the targets in view by default
 * (#GstPoscomDetect:response auto); #GstPoscomDetect:response-file (written
 * by `poscom-train --response-out` from a gray-step chart) or gamma,
 * black-level and white-level give it instead.
 *
 * In a stream the targets are followed from frame to frame
 * (#GstPoscomDetect:tracking, on by default): each is looked for only where
 * it moved to, by the same fine search, verification and identification as
 * a full detection, so a tracked target is as trustworthy as a detected
 * one; the whole frame is searched every
 * #GstPoscomDetect:full-scan-period frames, at once when a target is lost,
 * and after a flush, a new stream, new caps or a DISCONT buffer.
 * #GstPoscomDetect:threads shares one frame's work out over cores (same
 * results); each view's detector already runs on its own streaming thread.
 *
 * With no #GstPoscomDetect:calibration, targets whose edges the lens bends
 * are refined with their own radial lens term; once that is plainly the
 * case (10 targets, a quarter of those found) one warning says to set the
 * calibration, which corrects the lens exactly.
 *
 * #GstPoscomDetect:processing-latency is reported in the LATENCY query, so
 * live pipelines (poscomstereo's timeout, synchronised sinks) wait for the
 * detection without a hand-set latency.
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=10 ! video/x-raw,format=GRAY8 !
 *   poscomdetect post-messages=true ! fakesink
 * ]|
 */
#include "gstposcomdetect.h"

#include "gst/poscom/poscom-bridge.h"
#include "gstposcomcommon.h"
#include "gstposcomdetectengine.h"
#include "gstposcomdetectframe.h"
#include "gstposcomdetectmessages.h"
#include "gstposcomdetectproperties.h"
#include "poscom/core/error.h"
#include "poscom/detect/auto_response.h"
#include "poscom/detect/detector.h"

#include <gst/video/gstvideometa.h>
#include <memory>
#include <mutex>
#include <numeric>
#include <opencv2/core.hpp>

// Shared with gstposcomdetectmessages.cpp.
GST_DEBUG_CATEGORY(gst_poscom_detect_debug);
#define GST_CAT_DEFAULT gst_poscom_detect_debug

using namespace poscom::gstelement;

/* Automatic latency budget (processing-latency=-1). poscom-bench at
 * 1280x1024 on the shared 2-core machine: p99 29 ms plain, 65 ms on photo
 * texture; with a parallel build the two-view 640x512 pipeline at 60 fps
 * saw stalls of ~0.1 s more. 100 ms + 60 ns/px: 120 ms at 640x512, 179 ms
 * at 1280x1024. */
static constexpr GstClockTime kBudgetBaseNs = 100 * GST_MSECOND;
static constexpr GstClockTime kBudgetNsPerPx = 60;

#define DETECT_FORMATS "{ GRAY8, GRAY16_LE, I420, NV12, YUY2, UYVY }"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(DETECT_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(DETECT_FORMATS)));

G_DEFINE_TYPE_WITH_CODE(GstPoscomDetect, gst_poscom_detect,
                        GST_TYPE_VIDEO_FILTER,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_detect_debug,
                                                "poscomdetect", 0,
                                                "POSCOM target detector"));
GST_ELEMENT_REGISTER_DEFINE(poscomdetect, "poscomdetect", GST_RANK_NONE,
                            GST_TYPE_POSCOM_DETECT);

// Rebuild after a property change while running; a bad value keeps the
// detector that works and warns.
static void rebuild_if_running(GstPoscomDetect *self) {
  self->state->rebuild_if_running(
      GST_ELEMENT(self), [self] { return build_detector(self); }, "detector");
}

static void gst_poscom_detect_set_property(GObject *object, guint prop_id,
                                           const GValue *value,
                                           GParamSpec *pspec) {
  auto *self = GST_POSCOM_DETECT(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_CATALOG:
    replace_string(&self->catalog, value);
    break;
  case PROP_CALIBRATION:
    replace_string(&self->calibration, value);
    break;
  case PROP_RESPONSE_FILE:
    replace_string(&self->response_file, value);
    if (self->response_file && *self->response_file)
      self->response = GST_POSCOM_RESPONSE_FIXED;
    break;
  case PROP_VIEW:
    self->view = static_cast<GstPoscomView>(g_value_get_enum(value));
    break;
  case PROP_RESPONSE:
    self->response =
        static_cast<GstPoscomResponseMode>(g_value_get_enum(value));
    break;
  // A response given by hand is an override: it selects response=fixed.
  case PROP_GAMMA:
    self->gamma = g_value_get_double(value);
    self->response = GST_POSCOM_RESPONSE_FIXED;
    break;
  case PROP_BLACK_LEVEL:
    self->black_level = g_value_get_double(value);
    self->response = GST_POSCOM_RESPONSE_FIXED;
    break;
  case PROP_WHITE_LEVEL:
    self->white_level = g_value_get_double(value);
    self->response = GST_POSCOM_RESPONSE_FIXED;
    break;
  case PROP_SCAN_SPACING:
    self->scan_spacing = g_value_get_int(value);
    break;
  case PROP_TRACKING:
    self->tracking = g_value_get_boolean(value);
    break;
  case PROP_FULL_SCAN_PERIOD:
    self->full_scan_period = g_value_get_int(value);
    break;
  case PROP_THREADS:
    self->threads = g_value_get_int(value);
    break;
  case PROP_MIN_GRADIENT:
    self->min_gradient = g_value_get_double(value);
    break;
  case PROP_POST_MESSAGES:
    self->post_messages = g_value_get_boolean(value);
    GST_OBJECT_UNLOCK(self);
    return;
  case PROP_PROCESSING_LATENCY:
    self->processing_latency = g_value_get_int64(value);
    GST_OBJECT_UNLOCK(self);
    gst_element_post_message(GST_ELEMENT(self),
                             gst_message_new_latency(GST_OBJECT(self)));
    return;
  default:
    GST_OBJECT_UNLOCK(self);
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    return;
  }
  GST_OBJECT_UNLOCK(self);
  rebuild_if_running(self);
}

static void gst_poscom_detect_get_property(GObject *object, guint prop_id,
                                           GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_DETECT(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_CATALOG:
    g_value_set_string(value, self->catalog);
    break;
  case PROP_CALIBRATION:
    g_value_set_string(value, self->calibration);
    break;
  case PROP_RESPONSE_FILE:
    g_value_set_string(value, self->response_file);
    break;
  case PROP_VIEW:
    g_value_set_enum(value, self->view);
    break;
  case PROP_RESPONSE:
    g_value_set_enum(value, self->response);
    break;
  case PROP_GAMMA:
    g_value_set_double(value, self->gamma);
    break;
  case PROP_BLACK_LEVEL:
    g_value_set_double(value, self->black_level);
    break;
  case PROP_WHITE_LEVEL:
    g_value_set_double(value, self->white_level);
    break;
  case PROP_SCAN_SPACING:
    g_value_set_int(value, self->scan_spacing);
    break;
  case PROP_TRACKING:
    g_value_set_boolean(value, self->tracking);
    break;
  case PROP_FULL_SCAN_PERIOD:
    g_value_set_int(value, self->full_scan_period);
    break;
  case PROP_THREADS:
    g_value_set_int(value, self->threads);
    break;
  case PROP_TRACKED_FRAMES:
    g_value_set_uint64(value, self->tracked_frames);
    break;
  case PROP_FULL_SCAN_FRAMES:
    g_value_set_uint64(value, self->full_scan_frames);
    break;
  case PROP_MIN_GRADIENT:
    g_value_set_double(value, self->min_gradient);
    break;
  case PROP_POST_MESSAGES:
    g_value_set_boolean(value, self->post_messages);
    break;
  case PROP_FRAMES:
    g_value_set_uint64(value, self->frames);
    break;
  case PROP_TARGETS:
    g_value_set_uint64(value, self->targets);
    break;
  case PROP_REJECTIONS:
    g_value_set_uint64(value, self->rejections);
    break;
  case PROP_TRUNCATED_FRAMES:
    g_value_set_uint64(value, self->truncated_frames);
    break;
  case PROP_LAST_DETECT_MS:
    g_value_set_double(value, self->last_detect_ms);
    break;
  case PROP_UNIDENTIFIED:
    g_value_set_uint64(value, self->unidentified);
    break;
  case PROP_ESTIMATED_GAMMA:
    g_value_set_double(value, self->estimated_gamma);
    break;
  case PROP_ESTIMATED_BLACK_LEVEL:
    g_value_set_double(value, self->estimated_black_level);
    break;
  case PROP_RESPONSE_ESTABLISHED:
    g_value_set_boolean(value, self->response_established);
    break;
  case PROP_SATURATED:
    g_value_set_uint64(value, self->saturated);
    break;
  case PROP_DIM:
    g_value_set_uint64(value, self->dim);
    break;
  case PROP_PROCESSING_LATENCY:
    g_value_set_int64(value, self->processing_latency);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

// A bad catalog or calibration fails READY->PAUSED, before any buffer.
static gboolean gst_poscom_detect_start(GstBaseTransform *trans) {
  auto *self = GST_POSCOM_DETECT(trans);
  return self->state->start(
      GST_ELEMENT(self), [self] { return build_detector(self); },
      [self] {
        self->frames = self->targets = self->rejections = 0;
        self->truncated_frames = self->unidentified = 0;
        self->saturated = self->dim = 0;
        self->tracked_frames = self->full_scan_frames = 0;
        self->response_established = FALSE;
        self->state->lens_hint = {};
      },
      "detector", "check the catalog / calibration / response-file properties");
}

static gboolean gst_poscom_detect_stop(GstBaseTransform *trans) {
  GST_POSCOM_DETECT(trans)->state->stop(GST_OBJECT(trans));
  return TRUE;
}

static GstFlowReturn
gst_poscom_detect_transform_frame_ip(GstVideoFilter *filter,
                                     GstVideoFrame *frame) {
  auto *self = GST_POSCOM_DETECT(filter);
  GST_OBJECT_LOCK(self);
  std::shared_ptr<const DetectEngine> det = self->state->engine;
  const GstPoscomView view = self->view;
  const bool post = self->post_messages;
  const guint64 frame_no = self->frames;
  GST_OBJECT_UNLOCK(self);
  const int width = GST_VIDEO_FRAME_WIDTH(frame);
  const int height = GST_VIDEO_FRAME_HEIGHT(frame);
  const cv::Mat image = luma_view(frame);
  FrameResult r;
  try {
    const bool reset =
        self->state->reset_tracks.exchange(false) ||
        GST_BUFFER_FLAG_IS_SET(frame->buffer, GST_BUFFER_FLAG_DISCONT);
    r = detect_frame(*det, image, reset);
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Detection failed: %s", e.what()),
                      (nullptr));
    return GST_FLOW_ERROR;
  }
  const poscom::ViewDetections &dets = r.detections;
  const poscom::DetectorStats &stats = r.stats;
  const auto c_dets = poscom::gstbridge::to_c_view(dets);
  const auto &targets = c_dets.targets;
  GstBuffer *buf = frame->buffer;
  const GstPoscomViewDetections borrowed = c_dets.borrowed(view, width, height);
  GstPoscomDetectionMeta *meta =
      gst_buffer_add_poscom_view_detections_meta(buf, &borrowed, frame_no);
  attach_roi_metas(buf, targets, view, width, height);
  const int rejected =
      std::accumulate(stats.rejections.begin(), stats.rejections.end(), 0);
  const bool truncated = stats.graph_truncated || stats.hypotheses_truncated;
  GST_LOG_OBJECT(self,
                 "frame %" G_GUINT64_FORMAT ": %zu targets, %d rejected, "
                 "%.2f ms%s",
                 frame_no, targets.size(), rejected, stats.total_ms,
                 truncated ? ", truncated" : "");
  if (truncated)
    GST_DEBUG_OBJECT(self,
                     "frame %" G_GUINT64_FORMAT
                     " hit a work bound (%s%s%s): its result may be incomplete",
                     frame_no, stats.graph_truncated ? "max graph tests" : "",
                     stats.graph_truncated && stats.hypotheses_truncated ? ", "
                                                                         : "",
                     stats.hypotheses_truncated ? "max hypotheses" : "");
  GST_OBJECT_LOCK(self);
  self->frames++;
  self->targets += targets.size();
  self->rejections += guint64(rejected);
  self->truncated_frames += truncated;
  self->last_detect_ms = stats.total_ms;
  self->unidentified += dets.unidentified.size();
  self->saturated += guint64(stats.saturated_targets);
  self->dim += guint64(stats.dim_targets);
  self->tracked_frames += r.tracked_only;
  self->full_scan_frames += !r.tracked_only;
  GST_OBJECT_UNLOCK(self);
  warn_exposure(self, stats);
  hint_lens(self, stats, dets);
  if (post && meta) {
    GstStructure *s = gst_poscom_detection_meta_to_structure(meta);
    gst_structure_set(s, "pts", G_TYPE_UINT64, GST_BUFFER_PTS(buf), "truncated",
                      G_TYPE_BOOLEAN, gboolean(truncated), "unidentified",
                      G_TYPE_UINT, guint(dets.unidentified.size()), "saturated",
                      G_TYPE_UINT, guint(stats.saturated_targets), "dim",
                      G_TYPE_UINT, guint(stats.dim_targets), "curved",
                      G_TYPE_UINT, guint(stats.curved_targets), "full-scan",
                      G_TYPE_STRING, r.full_scan, nullptr);
    gst_element_post_message(GST_ELEMENT(self),
                             gst_message_new_element(GST_OBJECT(self), s));
  }
  if (det->automatic) // after the frame's own message
    note_response(self, det->automatic->tracker());
  return GST_FLOW_OK;
}

// The automatic latency budget: the slowest detection measured at this
// frame size plus a margin for a loaded machine (see kBudget* below).
static GstClockTime auto_latency_budget(guint64 frame_px) {
  return kBudgetBaseNs + frame_px * kBudgetNsPerPx;
}

static GstClockTime latency_budget(GstPoscomDetect *self) {
  GST_OBJECT_LOCK(self);
  const gint64 set = self->processing_latency;
  const guint64 px = self->state->frame_px;
  GST_OBJECT_UNLOCK(self);
  return set >= 0 ? GstClockTime(set) : auto_latency_budget(px);
}

// A frame leaves this element up to the detection time after it came in:
// downstream live aggregators and synchronised sinks must wait that long.
static gboolean gst_poscom_detect_query(GstBaseTransform *trans,
                                        GstPadDirection direction,
                                        GstQuery *query) {
  gboolean result = FALSE;
  if (answer_latency_query(trans, direction, query,
                           latency_budget(GST_POSCOM_DETECT(trans)), &result))
    return result;
  return GST_BASE_TRANSFORM_CLASS(gst_poscom_detect_parent_class)
      ->query(trans, direction, query);
}

// The automatic budget follows the frame size: tell the pipeline when it
// changes.
static void note_frame_size(GstPoscomDetect *self, const GstVideoInfo *info) {
  const guint64 px = guint64(info->width) * guint64(info->height);
  GST_OBJECT_LOCK(self);
  const bool changed = self->state->frame_px != px;
  self->state->frame_px = px;
  const bool automatic = self->processing_latency < 0;
  GST_OBJECT_UNLOCK(self);
  if (changed && automatic)
    gst_element_post_message(GST_ELEMENT(self),
                             gst_message_new_latency(GST_OBJECT(self)));
}

// Limited-range caps change the response the detector linearises with.
static void note_colour_range(GstPoscomDetect *self, const GstVideoInfo *info) {
  const bool limited =
      GST_VIDEO_INFO_COLORIMETRY(info).range == GST_VIDEO_COLOR_RANGE_16_235 &&
      GST_VIDEO_INFO_COMP_DEPTH(info, 0) == 8;
  GST_OBJECT_LOCK(self);
  const bool changed = self->state->limited_range != limited;
  self->state->limited_range = limited;
  GST_OBJECT_UNLOCK(self);
  if (changed)
    rebuild_if_running(self);
}

// Edge undistortion with a calibration of another image size would move
// every vertex: refuse such caps, naming the file and both sizes.
static gboolean gst_poscom_detect_set_info(GstVideoFilter *filter, GstCaps *,
                                           GstVideoInfo *in_info, GstCaps *,
                                           GstVideoInfo *) {
  auto *self = GST_POSCOM_DETECT(filter);
  self->state->reset_tracks = true; // new caps: the motion starts again
  note_frame_size(self, in_info);
  note_colour_range(self, in_info);
  GST_OBJECT_LOCK(self);
  std::shared_ptr<const DetectEngine> det = self->state->engine;
  const std::string calib = self->calibration ? self->calibration : "";
  GST_OBJECT_UNLOCK(self);
  if (!det)
    return TRUE;
  const poscom::DetectorOptions &o = det->options();
  int width = 0, height = 0; // calibrated size; 0: no file, or no size in it
  if (o.camera)
    width = o.camera->width, height = o.camera->height;
  else if (o.lens)
    width = o.lens->image_width(), height = o.lens->image_height();
  return caps_fit_calibration(GST_ELEMENT(self), det, width, height, calib,
                              in_info);
}

static void gst_poscom_detect_init(GstPoscomDetect *self) {
  self->catalog = nullptr;
  self->calibration = nullptr;
  self->response_file = nullptr;
  self->view = DEFAULT_VIEW;
  self->response = DEFAULT_RESPONSE;
  self->gamma = DEFAULT_GAMMA;
  self->black_level = DEFAULT_BLACK_LEVEL;
  self->white_level = DEFAULT_WHITE_LEVEL;
  self->scan_spacing = DEFAULT_SCAN_SPACING;
  self->min_gradient = DEFAULT_MIN_GRADIENT;
  self->post_messages = DEFAULT_POST_MESSAGES;
  self->processing_latency = DEFAULT_PROCESSING_LATENCY;
  self->tracking = DEFAULT_TRACKING;
  self->full_scan_period = DEFAULT_FULL_SCAN_PERIOD;
  self->threads = DEFAULT_THREADS;
  self->tracked_frames = self->full_scan_frames = 0;
  self->frames = self->targets = self->rejections = 0;
  self->truncated_frames = self->unidentified = 0;
  self->saturated = self->dim = 0;
  self->last_detect_ms = 0.0;
  self->estimated_gamma = DEFAULT_GAMMA;
  self->estimated_black_level = DEFAULT_BLACK_LEVEL;
  self->response_established = FALSE;
  self->state = new GstPoscomDetectState();
  gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), TRUE);
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}

static void gst_poscom_detect_finalize(GObject *object) {
  auto *self = GST_POSCOM_DETECT(object);
  g_free(self->catalog);
  g_free(self->calibration);
  g_free(self->response_file);
  delete self->state;
  G_OBJECT_CLASS(gst_poscom_detect_parent_class)->finalize(object);
}

// A flush seek or a new stream breaks the motion the tracks predict.
static gboolean gst_poscom_detect_sink_event(GstBaseTransform *trans,
                                             GstEvent *event) {
  auto *self = GST_POSCOM_DETECT(trans);
  if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP ||
      GST_EVENT_TYPE(event) == GST_EVENT_STREAM_START)
    self->state->reset_tracks = true;
  return GST_BASE_TRANSFORM_CLASS(gst_poscom_detect_parent_class)
      ->sink_event(trans, event);
}

static void gst_poscom_detect_class_init(GstPoscomDetectClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *tc = GST_BASE_TRANSFORM_CLASS(klass);
  auto *vc = GST_VIDEO_FILTER_CLASS(klass);
  oc->set_property = gst_poscom_detect_set_property;
  oc->get_property = gst_poscom_detect_get_property;
  oc->finalize = gst_poscom_detect_finalize;
  gst_poscom_detect_install_properties(oc);
  gst_element_class_add_static_pad_template(ec, &sink_template);
  gst_element_class_add_static_pad_template(ec, &src_template);
  gst_element_class_set_static_metadata(
      ec, "POSCOM target detector", "Filter/Analyzer/Video",
      "Finds two-stripe targets, identifies them by brightness ratio and "
      "attaches their sub-pixel vertices as metadata",
      "POSCOM developers");
  tc->start = gst_poscom_detect_start;
  tc->stop = gst_poscom_detect_stop;
  tc->prepare_output_buffer = passthrough_output_buffer;
  tc->query = gst_poscom_detect_query;
  tc->sink_event = gst_poscom_detect_sink_event;
  vc->transform_frame_ip = gst_poscom_detect_transform_frame_ip;
  vc->set_info = gst_poscom_detect_set_info;
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_VIEW, GstPluginAPIFlags(0));
  gst_type_mark_as_plugin_api(GST_TYPE_POSCOM_RESPONSE_MODE,
                              GstPluginAPIFlags(0));
}
