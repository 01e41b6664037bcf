/**
 * SECTION:element-poscomlocate
 * @title: poscomlocate
 *
 * Computes the 6-DoF pose of every target seen in both views of a stereo
 * stream (a #GstPoscomStereoMeta from poscomstereo): pairs vertices,
 * triangulates them with the calibrated stereo model and fits the target
 * model (thesis 5.3). Attaches a #GstPoscomPoseMeta (with counted reasons
 * for targets that got no pose) and posts a `poscom-pose` element message
 * per frame. The picture is passed through.
 *
 * #GstPoscomLocate:continuity (on by default) keeps the half-turn labelling
 * of each target followed from frame to frame, so a turning target's pose
 * changes smoothly; a flush seek, a new stream, new caps or a discontinuity
 * starts again from the rule.
 *
 * #GstPoscomLocate:rig names the rig in every pose line (`"rig"`) and
 * meta, so that the plant tells several rigs apart; poscompublish warns
 * when its own rig (its topics) differs.
 *
 * #GstPoscomLocate:reference picks the frame of the results: `left-camera`,
 * `world` (needs a world map or `world_from_left` in the calibration), a
 * target id (`4` or `target:4`), or empty for automatic.
 *
 * #GstPoscomLocate:handeye takes the eye-to-hand result of `poscom-handeye`
 * (docs/handeye.md): the poses are located in the rig frame the result was
 * solved in and come out in the robot base (`"reference": "base"`).
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 multifilesrc location=left_%04d.png stop-index=9
 *   caps=image/png,framerate=10/1 ! pngdec ! videoconvert !
 *   video/x-raw,format=GRAY8 ! poscomdetect ! s.sink_0
 *   multifilesrc location=right_%04d.png stop-index=9
 *   caps=image/png,framerate=10/1 ! pngdec ! videoconvert !
 *   video/x-raw,format=GRAY8 ! poscomdetect view=right ! s.sink_1
 *   poscomstereo name=s ! poscomlocate calibration=calib.yml ! fakesink
 * ]|
 */
#include "gstposcomlocate.h"

#include "gst/poscom/poscom-bridge.h"
#include "gstposcomcommon.h"
#include "gstposcomlocateengine.h"
#include "poscom/core/json_lines.h"
#include "poscom/stereo/locator.h"
#include "poscom/stereo/pose_continuity.h"

#include <gst/video/video.h>
#include <memory>
#include <mutex>

GST_DEBUG_CATEGORY_STATIC(gst_poscom_locate_debug);
#define GST_CAT_DEFAULT gst_poscom_locate_debug

using namespace poscom::gstelement;

struct _GstPoscomLocateState : EngineState<poscom::Locator> {
  /// Labelling continuity over the stream (made at start, reset on a
  /// flush, a new stream, new caps or a discontinuity); the streaming
  /// thread and event handling share it under `continuity_lock`.
  std::unique_ptr<poscom::PoseContinuity> continuity;
  std::mutex continuity_lock;

  void reset_continuity() {
    std::lock_guard<std::mutex> lock(continuity_lock);
    if (continuity)
      continuity->reset();
  }
};

enum {
  PROP_0,
  PROP_CALIBRATION,
  PROP_CATALOG,
  PROP_WORLD_MAP,
  PROP_REFERENCE,
  PROP_MAX_RMS_MM,
  PROP_MAX_REPROJECTION_PX,
  PROP_POST_MESSAGES,
  PROP_FRAMES,
  PROP_LOCATED,
  PROP_REJECTED,
  PROP_UNMATCHED,
  PROP_LAST_RMS_MM,
  PROP_PROCESSING_LATENCY,
  PROP_CONTINUITY,
  PROP_RIG,
  PROP_HANDEYE,
};

#define DEFAULT_MAX_RMS_MM (poscom::LocatorOptions{}.max_rms_mm)
#define DEFAULT_MAX_REPROJECTION_PX                                            \
  (poscom::LocatorOptions{}.max_reprojection_px)
#define DEFAULT_POST_MESSAGES TRUE
#define DEFAULT_CONTINUITY TRUE
/* Pose of 7 targets takes well under a millisecond; 10 ms covers a loaded
 * machine's scheduling delay. */
#define DEFAULT_PROCESSING_LATENCY (10 * GST_MSECOND)

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS("video/x-raw(ANY)"));

G_DEFINE_TYPE_WITH_CODE(GstPoscomLocate, gst_poscom_locate,
                        GST_TYPE_BASE_TRANSFORM,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_locate_debug,
                                                "poscomlocate", 0,
                                                "POSCOM stereo pose"));
GST_ELEMENT_REGISTER_DEFINE(poscomlocate, "poscomlocate", GST_RANK_NONE,
                            GST_TYPE_POSCOM_LOCATE);

static void rebuild_if_running(GstPoscomLocate *self) {
  self->state->rebuild_if_running(
      GST_ELEMENT(self), [self] { return build_locator(self); }, "locator");
}

static void gst_poscom_locate_set_property(GObject *object, guint prop_id,
                                           const GValue *value,
                                           GParamSpec *pspec) {
  auto *self = GST_POSCOM_LOCATE(object);
  GstObject *obj = GST_OBJECT(self);
  switch (prop_id) {
  case PROP_CALIBRATION:
    set_locked_string(obj, &self->calibration, value);
    break;
  case PROP_CATALOG:
    set_locked_string(obj, &self->catalog, value);
    break;
  case PROP_WORLD_MAP:
    set_locked_string(obj, &self->world_map, value);
    break;
  case PROP_REFERENCE:
    set_locked_string(obj, &self->reference, value);
    break;
  case PROP_HANDEYE:
    set_locked_string(obj, &self->handeye, value);
    break;
  case PROP_RIG: {
    const gchar *rig = g_value_get_string(value);
    GST_OBJECT_LOCK(self);
    self->rig = rig && *rig ? g_intern_string(rig) : nullptr;
    GST_OBJECT_UNLOCK(self);
    break;
  }
  case PROP_MAX_RMS_MM:
    GST_OBJECT_LOCK(self);
    self->max_rms_mm = g_value_get_double(value);
    GST_OBJECT_UNLOCK(self);
    break;
  case PROP_MAX_REPROJECTION_PX:
    GST_OBJECT_LOCK(self);
    self->max_reprojection_px = g_value_get_double(value);
    GST_OBJECT_UNLOCK(self);
    break;
  case PROP_POST_MESSAGES:
    GST_OBJECT_LOCK(self);
    self->post_messages = g_value_get_boolean(value);
    GST_OBJECT_UNLOCK(self);
    return;
  case PROP_CONTINUITY:
    GST_OBJECT_LOCK(self);
    self->continuity = g_value_get_boolean(value);
    GST_OBJECT_UNLOCK(self);
    break;
  case PROP_PROCESSING_LATENCY:
    GST_OBJECT_LOCK(self);
    self->processing_latency = g_value_get_uint64(value);
    GST_OBJECT_UNLOCK(self);
    gst_element_post_message(GST_ELEMENT(self),
                             gst_message_new_latency(GST_OBJECT(self)));
    return;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    return;
  }
  rebuild_if_running(self);
}

static void gst_poscom_locate_get_property(GObject *object, guint prop_id,
                                           GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_LOCATE(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_CALIBRATION:
    g_value_set_string(value, self->calibration);
    break;
  case PROP_CATALOG:
    g_value_set_string(value, self->catalog);
    break;
  case PROP_WORLD_MAP:
    g_value_set_string(value, self->world_map);
    break;
  case PROP_REFERENCE:
    g_value_set_string(value, self->reference);
    break;
  case PROP_HANDEYE:
    g_value_set_string(value, self->handeye);
    break;
  case PROP_RIG:
    g_value_set_string(value, self->rig);
    break;
  case PROP_MAX_RMS_MM:
    g_value_set_double(value, self->max_rms_mm);
    break;
  case PROP_MAX_REPROJECTION_PX:
    g_value_set_double(value, self->max_reprojection_px);
    break;
  case PROP_POST_MESSAGES:
    g_value_set_boolean(value, self->post_messages);
    break;
  case PROP_PROCESSING_LATENCY:
    g_value_set_uint64(value, self->processing_latency);
    break;
  case PROP_CONTINUITY:
    g_value_set_boolean(value, self->continuity);
    break;
  case PROP_FRAMES:
    g_value_set_uint64(value, self->frames);
    break;
  case PROP_LOCATED:
    g_value_set_uint64(value, self->located);
    break;
  case PROP_REJECTED:
    g_value_set_uint64(value, self->rejected);
    break;
  case PROP_UNMATCHED:
    g_value_set_uint64(value, self->unmatched);
    break;
  case PROP_LAST_RMS_MM:
    g_value_set_double(value, self->last_rms_mm);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static gboolean gst_poscom_locate_start(GstBaseTransform *trans) {
  auto *self = GST_POSCOM_LOCATE(trans);
  if (!self->state->start(
          GST_ELEMENT(self), [self] { return build_locator(self); },
          [self] {
            self->frames = self->located = self->rejected = self->unmatched = 0;
          },
          "locator",
          "check the calibration / catalog / world-map / reference / handeye "
          "properties"))
    return FALSE;
  auto loc = self->state->current(GST_OBJECT(self));
  std::lock_guard<std::mutex> lock(self->state->continuity_lock);
  self->state->continuity =
      std::make_unique<poscom::PoseContinuity>(loc->catalog());
  return TRUE;
}

// A flush seek, a new stream or new caps: the targets seen before are not
// followed across it, the rule labels them afresh.
static gboolean gst_poscom_locate_sink_event(GstBaseTransform *trans,
                                             GstEvent *event) {
  switch (GST_EVENT_TYPE(event)) {
  case GST_EVENT_FLUSH_STOP:
  case GST_EVENT_STREAM_START:
  case GST_EVENT_CAPS:
    GST_POSCOM_LOCATE(trans)->state->reset_continuity();
    break;
  default:
    break;
  }
  return GST_BASE_TRANSFORM_CLASS(gst_poscom_locate_parent_class)
      ->sink_event(trans, event);
}

// Keeps each followed target's half-turn labelling (PoseContinuity).
static void continue_labelling(GstPoscomLocate *self, GstBuffer *buf,
                               poscom::FramePoses &poses) {
  GstPoscomLocateState &st = *self->state;
  std::lock_guard<std::mutex> lock(st.continuity_lock);
  if (!st.continuity)
    return;
  if (GST_BUFFER_FLAG_IS_SET(buf, GST_BUFFER_FLAG_DISCONT))
    st.continuity->reset();
  st.continuity->apply(poses);
}

static gboolean gst_poscom_locate_stop(GstBaseTransform *trans) {
  GST_POSCOM_LOCATE(trans)->state->stop(GST_OBJECT(trans));
  return TRUE;
}

// LocateStats -> counted reasons of the meta (only non-zero counts stay).
static void add_reasons(GstPoscomPoseMeta *meta, const poscom::LocateStats &s) {
  gst_poscom_pose_meta_add_reason(meta, "unmatched-left",
                                  guint(s.match.unmatched_left));
  gst_poscom_pose_meta_add_reason(meta, "unmatched-right",
                                  guint(s.match.unmatched_right));
  for (int r = 0; r < poscom::kLocateRejectionCount; ++r)
    gst_poscom_pose_meta_add_reason(
        meta, poscom::to_string(poscom::LocateRejection(r)),
        guint(s.rejections[r]));
  gst_poscom_pose_meta_add_reason(meta, "world-outlier",
                                  guint(s.world_targets_dropped));
  gst_poscom_pose_meta_add_reason(meta, "reference-unavailable",
                                  s.reference_problem.empty() ? 0u : 1u);
  // One mapped target only: its half turn is a guess (the rig pose used the
  // left-view labelling); say so rather than pass it silently.
  gst_poscom_pose_meta_add_reason(meta, "world-half-turn-ambiguous",
                                  s.world_half_turn_ambiguous ? 1u : 0u);
}

static GstPoscomPoseMeta *attach_poses(GstBuffer *buf, guint64 frame,
                                       const poscom::FramePoses &poses,
                                       const poscom::LocateStats &stats) {
  GstPoscomPoseMeta *meta =
      gst_buffer_add_poscom_pose_meta(buf, frame, poses.reference.c_str());
  const auto c = poscom::gstbridge::to_c_poses(poses);
  gst_poscom_pose_meta_set_poses(meta, c.data(), guint(c.size()));
  if (poses.T_world_left) {
    gdouble pos[3], rot[9];
    poscom::gstbridge::isometry_to_c(*poses.T_world_left, pos, rot);
    gst_poscom_pose_meta_set_rig_pose(meta, pos, rot);
  }
  add_reasons(meta, stats);
  return meta;
}

// Detections of another image size than the calibration's would
// triangulate to a wrong pose: no pose, a counted reason instead. A
// calibration without a size takes the first frame's.
static bool
views_match_calibration(GstPoscomLocate *self,
                        const std::shared_ptr<const poscom::Locator> &loc,
                        const GstPoscomStereoMeta &m) {
  const HeldSize held = held_image_size(
      GST_ELEMENT(self), loc, loc->model().image_width(),
      loc->model().image_height(), m.views[0].width, m.views[0].height);
  for (const GstPoscomViewDetections &v : m.views)
    if (!held.fits(v.width, v.height))
      return false;
  return true;
}

static GstFlowReturn gst_poscom_locate_transform_ip(GstBaseTransform *trans,
                                                    GstBuffer *buf) {
  auto *self = GST_POSCOM_LOCATE(trans);
  GST_OBJECT_LOCK(self);
  std::shared_ptr<const poscom::Locator> loc = self->state->engine;
  const bool post = self->post_messages;
  const bool continuity = self->continuity;
  const gchar *rig = self->rig;
  GST_OBJECT_UNLOCK(self);
  GstPoscomStereoMeta *stereo = gst_buffer_get_poscom_stereo_meta(buf);
  poscom::FramePoses poses;
  poscom::LocateStats stats;
  guint64 frame = 0;
  const bool size_ok = !stereo || views_match_calibration(self, loc, *stereo);
  if (stereo)
    frame = stereo->frame;
  if (stereo && size_ok) {
    try {
      poses = loc->locate(poscom::gstbridge::from_c(stereo->views[0]),
                          poscom::gstbridge::from_c(stereo->views[1]), &stats);
    } catch (const std::exception &e) {
      GST_ELEMENT_ERROR(self, STREAM, FAILED,
                        ("Pose computation failed: %s", e.what()), (nullptr));
      return GST_FLOW_ERROR;
    }
  }
  if (continuity)
    continue_labelling(self, buf, poses);
  GstPoscomPoseMeta *meta = attach_poses(buf, frame, poses, stats);
  gst_poscom_pose_meta_set_rig(meta, rig);
  if (!stereo)
    gst_poscom_pose_meta_add_reason(meta, "no-stereo-meta", 1);
  if (!size_ok) {
    gst_poscom_pose_meta_add_reason(meta, "image-size-mismatch", 1);
    GST_WARNING_OBJECT(self, "views %dx%d / %dx%d, calibration %dx%d",
                       stereo->views[0].width, stereo->views[0].height,
                       stereo->views[1].width, stereo->views[1].height,
                       loc->model().image_width(), loc->model().image_height());
  }
  if (!stats.reference_problem.empty())
    GST_WARNING_OBJECT(self, "reference: %s", stats.reference_problem.c_str());
  const guint64 rejected = (size_ok ? 0 : 1) + stats.rejected_total();
  GST_OBJECT_LOCK(self);
  self->frames++;
  self->located += poses.targets.size();
  self->rejected += rejected;
  self->unmatched += guint64(stats.match.unmatched_left);
  if (!poses.targets.empty())
    self->last_rms_mm = poses.targets.front().rms_mm;
  GST_OBJECT_UNLOCK(self);
  if (post) {
    GstStructure *s = gst_poscom_pose_meta_to_structure(meta);
    gst_structure_set(s, "pts", G_TYPE_UINT64, GST_BUFFER_PTS(buf), nullptr);
    gst_element_post_message(GST_ELEMENT(self),
                             gst_message_new_element(GST_OBJECT(self), s));
  }
  return GST_FLOW_OK;
}

static void gst_poscom_locate_init(GstPoscomLocate *self) {
  self->calibration = self->catalog = self->world_map = nullptr;
  self->reference = nullptr;
  self->handeye = nullptr;
  self->rig = nullptr;
  self->max_rms_mm = DEFAULT_MAX_RMS_MM;
  self->max_reprojection_px = DEFAULT_MAX_REPROJECTION_PX;
  self->post_messages = DEFAULT_POST_MESSAGES;
  self->processing_latency = DEFAULT_PROCESSING_LATENCY;
  self->continuity = DEFAULT_CONTINUITY;
  self->frames = self->located = self->rejected = self->unmatched = 0;
  self->last_rms_mm = 0.0;
  self->state = new GstPoscomLocateState();
  gst_base_transform_set_passthrough(GST_BASE_TRANSFORM(self), TRUE);
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}

static void gst_poscom_locate_finalize(GObject *object) {
  auto *self = GST_POSCOM_LOCATE(object);
  g_free(self->calibration);
  g_free(self->catalog);
  g_free(self->world_map);
  g_free(self->handeye);
  g_free(self->reference);
  delete self->state;
  G_OBJECT_CLASS(gst_poscom_locate_parent_class)->finalize(object);
}

static void install_properties(GObjectClass *oc) {
  const auto rw = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                              GST_PARAM_MUTABLE_PLAYING);
  const auto ro = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  g_object_class_install_property(
      oc, PROP_CALIBRATION,
      g_param_spec_string(
          "calibration", "Calibration",
          "Stereo calibration file (required): "
          "OpenCV YAML/JSON pinhole or dlt, or the thesis .txt coefficients",
          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_CATALOG,
      g_param_spec_string("catalog", "Catalog",
                          "Target catalog JSON file (empty: the thesis's "
                          "seven targets)",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_WORLD_MAP,
      g_param_spec_string("world-map", "World map",
                          "Fixed targets of the cell (JSON); places the "
                          "rig in the cell frame",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_REFERENCE,
      g_param_spec_string("reference", "Reference",
                          "Frame of the poses: left-camera, world, "
                          "model, a target id, or empty for automatic",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_HANDEYE,
      g_param_spec_string("handeye", "Hand-eye result",
                          "Eye-to-hand RESULT.json of poscom-handeye: poses "
                          "in the robot base (reference 'base')",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_RIG,
      g_param_spec_string("rig", "Rig",
                          "The rig's name in every pose line and meta "
                          "(letters, digits, '-', '_', '.'; NULL: not named)",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_MAX_RMS_MM,
      g_param_spec_double("max-rms-mm", "Maximum RMS",
                          "Reject a target whose vertices miss the "
                          "fitted model by more than this (mm)",
                          0.0, 1000.0, DEFAULT_MAX_RMS_MM, rw));
  g_object_class_install_property(
      oc, PROP_MAX_REPROJECTION_PX,
      g_param_spec_double(
          "max-reprojection-px", "Maximum reprojection",
          "Reject a target whose fitted model reprojects worse than this (px)",
          0.0, 1000.0, DEFAULT_MAX_REPROJECTION_PX, rw));
  g_object_class_install_property(
      oc, PROP_POST_MESSAGES,
      g_param_spec_boolean("post-messages", "Post messages",
                           "Post a poscom-pose element message "
                           "per frame",
                           DEFAULT_POST_MESSAGES, rw));
  g_object_class_install_property(
      oc, PROP_PROCESSING_LATENCY,
      g_param_spec_uint64("processing-latency", "Processing latency",
                          "Latency reported to the pipeline: the longest a "
                          "pair may take here (ns)",
                          0, G_MAXUINT64, DEFAULT_PROCESSING_LATENCY,
                          GParamFlags(G_PARAM_READWRITE |
                                      G_PARAM_STATIC_STRINGS |
                                      GST_PARAM_MUTABLE_PLAYING)));
  g_object_class_install_property(
      oc, PROP_CONTINUITY,
      g_param_spec_boolean(
          "continuity", "Continuity",
          "Keep the half-turn labelling of a target followed from frame to "
          "frame (symmetry \"continued:<rule>\"); off: the rule alone, "
          "which turns the published pose by 180 deg when the target's x "
          "axis crosses the rule's boundary",
          DEFAULT_CONTINUITY, rw));
  g_object_class_install_property(oc, PROP_FRAMES,
                                  g_param_spec_uint64("frames", "Frames",
                                                      "Stereo frames processed",
                                                      0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(oc, PROP_LOCATED,
                                  g_param_spec_uint64("located", "Located",
                                                      "Target poses published",
                                                      0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_REJECTED,
      g_param_spec_uint64("rejected", "Rejected",
                          "Targets rejected, every reason together (as "
                          "the counted reasons of the pose meta)",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_UNMATCHED,
      g_param_spec_uint64("unmatched", "Unmatched",
                          "Left-view targets without a partner in the right "
                          "view (ids or epipolar distance disagree)",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_LAST_RMS_MM,
      g_param_spec_double("last-rms-mm", "Last RMS",
                          "RMS model fit of the first pose of the last "
                          "frame that had one (mm)",
                          0.0, G_MAXDOUBLE, 0.0, ro));
}

// A pair leaves this element up to the pose time after it came in.
static gboolean gst_poscom_locate_query(GstBaseTransform *trans,
                                        GstPadDirection direction,
                                        GstQuery *query) {
  auto *self = GST_POSCOM_LOCATE(trans);
  GST_OBJECT_LOCK(self);
  const GstClockTime budget = self->processing_latency;
  GST_OBJECT_UNLOCK(self);
  gboolean result = FALSE;
  if (poscom::gstelement::answer_latency_query(trans, direction, query, budget,
                                               &result))
    return result;
  return GST_BASE_TRANSFORM_CLASS(gst_poscom_locate_parent_class)
      ->query(trans, direction, query);
}

static void gst_poscom_locate_class_init(GstPoscomLocateClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *tc = GST_BASE_TRANSFORM_CLASS(klass);
  oc->set_property = gst_poscom_locate_set_property;
  oc->get_property = gst_poscom_locate_get_property;
  oc->finalize = gst_poscom_locate_finalize;
  install_properties(oc);
  gst_element_class_add_static_pad_template(ec, &sink_template);
  gst_element_class_add_static_pad_template(ec, &src_template);
  gst_element_class_set_static_metadata(
      ec, "POSCOM stereo pose", "Filter/Analyzer/Video",
      "Triangulates paired targets and fits their 6-DoF poses",
      "POSCOM developers");
  tc->start = gst_poscom_locate_start;
  tc->stop = gst_poscom_locate_stop;
  tc->sink_event = gst_poscom_locate_sink_event;
  tc->prepare_output_buffer = passthrough_output_buffer;
  tc->transform_ip = gst_poscom_locate_transform_ip;
  tc->query = gst_poscom_locate_query;
}
