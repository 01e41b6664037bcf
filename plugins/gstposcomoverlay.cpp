/**
 * SECTION:element-poscomoverlay
 * @title: poscomoverlay
 *
 * Draws what the POSCOM elements found into the picture: the 8 vertices
 * and outline of each target, its id and measured brightness ratio, and
 * for each pose its 3D axes and fit error. Targets found but not named are
 * outlined too, so that the user sees why they give no pose: orange with
 * "? r=RATIO" where the ratio names no id under the camera response the
 * evidence supports, magenta with "saturated" where the white card clips
 * (lower exposure or gain). With #GstPoscomOverlay:calibration
 * the axes are the pose projected through the stereo model; without, the x
 * and y axes come from the detection alone (the model-to-image homography).
 * Works on side-by-side stereo frames (both views), on single views, on
 * GRAY8 and common RGB / YUV formats (YUV: drawn into the luma plane).
 *
 * ## Example launch line
 * |[
 * gst-launch-1.0 videotestsrc num-buffers=10 ! video/x-raw,format=GRAY8 !
 *   poscomdetect ! poscomoverlay ! videoconvert ! fakesink
 * ]|
 */
#include "gstposcomoverlay.h"

#include "gst/poscom/poscom-bridge.h"
#include "gstposcomcommon.h"
#include "poscom/core/pinhole.h"
#include "poscom/core/target.h"
#include "poscom/detect/homography.h"
#include "poscom/stereo/relative_poses.h"

#include <cmath>
#include <memory>
#include <opencv2/imgproc.hpp>

GST_DEBUG_CATEGORY_STATIC(gst_poscom_overlay_debug);
#define GST_CAT_DEFAULT gst_poscom_overlay_debug

using namespace poscom::gstelement;

/// The calibration; null without one (axes from the detection alone).
struct _GstPoscomOverlayState : EngineState<poscom::StereoModel> {};

enum {
  PROP_0,
  PROP_CALIBRATION,
  PROP_AXIS_LENGTH_MM,
  PROP_LINE_WIDTH,
  PROP_FONT_SCALE,
  PROP_DRAW_TEXT,
  PROP_FRAMES,
  PROP_TARGETS_DRAWN,
  PROP_POSES_DRAWN,
  PROP_UNNAMED_DRAWN,
};

#define DEFAULT_AXIS_LENGTH_MM 50.0
#define DEFAULT_LINE_WIDTH 2
#define DEFAULT_FONT_SCALE 0.6
#define DEFAULT_DRAW_TEXT TRUE

#define OVERLAY_FORMATS                                                        \
  "{ GRAY8, RGB, BGR, RGBx, BGRx, xRGB, xBGR, RGBA, BGRA, ARGB, ABGR, I420, "  \
  "NV12 }"

static GstStaticPadTemplate sink_template = GST_STATIC_PAD_TEMPLATE(
    "sink", GST_PAD_SINK, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(OVERLAY_FORMATS)));
static GstStaticPadTemplate src_template = GST_STATIC_PAD_TEMPLATE(
    "src", GST_PAD_SRC, GST_PAD_ALWAYS,
    GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(OVERLAY_FORMATS)));

G_DEFINE_TYPE_WITH_CODE(GstPoscomOverlay, gst_poscom_overlay,
                        GST_TYPE_VIDEO_FILTER,
                        GST_DEBUG_CATEGORY_INIT(gst_poscom_overlay_debug,
                                                "poscomoverlay", 0,
                                                "POSCOM annotation"));
GST_ELEMENT_REGISTER_DEFINE(poscomoverlay, "poscomoverlay", GST_RANK_NONE,
                            GST_TYPE_POSCOM_OVERLAY);

namespace {

enum Hue { kTarget, kText, kAxisX, kAxisY, kAxisZ, kUnidentified, kSaturated };

/// The plane drawn into and how colours map onto its channels.
struct Canvas {
  cv::Mat mat;
  int r = 0, g = 1, b = 2; // channel of red, green, blue (colour formats)
  bool gray = false;
  int thickness = 2;
  double font_scale = 0.6;
  bool text = true;

  cv::Scalar colour(Hue h) const {
    static const double rgb[7][3] = {
        {255, 255, 0},  {255, 255, 255}, {255, 40, 40}, {40, 255, 40},
        {60, 120, 255}, {255, 140, 0},   {255, 0, 255}};
    if (gray) {
      // Unnamed targets dark, so they read differently from named ones.
      const double luma[7] = {255, 255, 200, 140, 80, 0, 0};
      return cv::Scalar(luma[h]);
    }
    cv::Scalar s(0, 0, 0, 255);
    s[r] = rgb[h][0];
    s[g] = rgb[h][1];
    s[b] = rgb[h][2];
    return s;
  }
};

cv::Point to_point(double x, double y) {
  return cv::Point(int(std::lround(x)), int(std::lround(y)));
}

// A channel layout per format: index of R, G, B in a pixel.
bool make_canvas(GstVideoFrame *frame, Canvas *c) {
  const GstVideoFormat f = GST_VIDEO_FRAME_FORMAT(frame);
  int type = CV_8UC1;
  switch (f) {
  case GST_VIDEO_FORMAT_GRAY8:
  case GST_VIDEO_FORMAT_I420:
  case GST_VIDEO_FORMAT_NV12:
    c->gray = true;
    break;
  case GST_VIDEO_FORMAT_RGB:
    type = CV_8UC3;
    *c = {{}, 0, 1, 2};
    break;
  case GST_VIDEO_FORMAT_BGR:
    type = CV_8UC3;
    *c = {{}, 2, 1, 0};
    break;
  case GST_VIDEO_FORMAT_RGBx:
  case GST_VIDEO_FORMAT_RGBA:
    type = CV_8UC4;
    *c = {{}, 0, 1, 2};
    break;
  case GST_VIDEO_FORMAT_BGRx:
  case GST_VIDEO_FORMAT_BGRA:
    type = CV_8UC4;
    *c = {{}, 2, 1, 0};
    break;
  case GST_VIDEO_FORMAT_xRGB:
  case GST_VIDEO_FORMAT_ARGB:
    type = CV_8UC4;
    *c = {{}, 1, 2, 3};
    break;
  case GST_VIDEO_FORMAT_xBGR:
  case GST_VIDEO_FORMAT_ABGR:
    type = CV_8UC4;
    *c = {{}, 3, 2, 1};
    break;
  default:
    return false;
  }
  c->mat = cv::Mat(GST_VIDEO_FRAME_HEIGHT(frame), GST_VIDEO_FRAME_WIDTH(frame),
                   type, GST_VIDEO_FRAME_PLANE_DATA(frame, 0),
                   size_t(GST_VIDEO_FRAME_PLANE_STRIDE(frame, 0)));
  return true;
}

void draw_label(const Canvas &c, const std::string &s, cv::Point at) {
  if (!c.text)
    return;
  // Dark outline first so the label reads on bright cards too.
  cv::putText(c.mat, s, at, cv::FONT_HERSHEY_SIMPLEX, c.font_scale,
              c.gray ? cv::Scalar(0) : cv::Scalar(0, 0, 0, 255),
              c.thickness + 2, cv::LINE_AA);
  cv::putText(c.mat, s, at, cv::FONT_HERSHEY_SIMPLEX, c.font_scale,
              c.colour(kText), c.thickness, cv::LINE_AA);
}

void draw_target(const Canvas &c, const GstPoscomTarget &t, double dx) {
  for (int s = 0; s < 2; ++s) {
    std::vector<cv::Point> quad;
    for (int i = 0; i < 4; ++i)
      quad.push_back(to_point(t.vertices_px[4 * s + i][0] + dx,
                              t.vertices_px[4 * s + i][1]));
    cv::polylines(c.mat, quad, true, c.colour(kTarget), c.thickness,
                  cv::LINE_AA);
  }
  for (const auto &v : t.vertices_px)
    cv::circle(c.mat, to_point(v[0] + dx, v[1]), c.thickness + 1,
               c.colour(kAxisX), -1, cv::LINE_AA);
  char label[64];
  g_snprintf(label, sizeof label, "%d r=%.3f", t.id, t.ratio);
  draw_label(c, label, to_point(t.center_px[0] + dx + 8, t.center_px[1] - 8));
}

// Outline and label only: an unnamed target has no id and no axes.
void draw_unnamed(const Canvas &c, const GstPoscomTarget &t, double dx, Hue hue,
                  const char *label) {
  for (int s = 0; s < 2; ++s) {
    std::vector<cv::Point> quad;
    for (int i = 0; i < 4; ++i)
      quad.push_back(to_point(t.vertices_px[4 * s + i][0] + dx,
                              t.vertices_px[4 * s + i][1]));
    cv::polylines(c.mat, quad, true, c.colour(hue), c.thickness, cv::LINE_AA);
  }
  draw_label(c, label, to_point(t.center_px[0] + dx + 8, t.center_px[1] - 8));
}

guint64 draw_unnamed_targets(const Canvas &c, const GstPoscomViewDetections &d,
                             double dx) {
  char label[64];
  for (guint k = 0; k < d.n_unidentified; ++k) {
    g_snprintf(label, sizeof label, "? r=%.3f", d.unidentified[k].ratio);
    draw_unnamed(c, d.unidentified[k], dx, kUnidentified, label);
  }
  for (guint k = 0; k < d.n_saturated; ++k)
    draw_unnamed(c, d.saturated[k], dx, kSaturated, "saturated");
  return guint64(d.n_unidentified) + d.n_saturated;
}

// Without a calibration: x and y axes from the model -> image homography.
void draw_axes_2d(const Canvas &c, const GstPoscomTarget &t, double dx) {
  const poscom::TargetGeometry g;
  std::array<Eigen::Vector2d, GST_POSCOM_VERTEX_COUNT> px;
  for (int i = 0; i < GST_POSCOM_VERTEX_COUNT; ++i)
    px[i] = {t.vertices_px[i][0] + dx, t.vertices_px[i][1]};
  const auto axes = poscom::target_axes_px(g, px, g.total_width_mm() / 2);
  if (!axes)
    return;
  const auto at = [](const Eigen::Vector2d &p) {
    return cv::Point2d(p.x(), p.y());
  };
  cv::arrowedLine(c.mat, at((*axes)[0]), at((*axes)[1]), c.colour(kAxisX),
                  c.thickness, cv::LINE_AA);
  cv::arrowedLine(c.mat, at((*axes)[0]), at((*axes)[2]), c.colour(kAxisY),
                  c.thickness, cv::LINE_AA);
}

} // namespace

/// One view of the picture: its detections and where it sits.
struct ViewSlot {
  const GstPoscomViewDetections *dets;
  int view;  // 0 left, 1 right
  double dx; // x offset of the view in the picture
};

// T_model_ref: the poses' reference frame -> the stereo model's.
static bool draw_pose_3d(const Canvas &c, const poscom::StereoModel &model,
                         const Eigen::Isometry3d &T_model_ref,
                         const GstPoscomPose &p, const ViewSlot &slot,
                         double axis_mm) {
  const Eigen::Isometry3d T =
      poscom::gstbridge::isometry_from_c(p.position_mm, p.rotation);
  const double scale = model.image_width() > 0 && slot.dets->width > 0
                           ? double(slot.dets->width) / model.image_width()
                           : 1.0;
  const Eigen::Vector3d pts[4] = {
      {0, 0, 0}, {axis_mm, 0, 0}, {0, axis_mm, 0}, {0, 0, axis_mm}};
  cv::Point2d img[4];
  for (int k = 0; k < 4; ++k) {
    const auto px = model.project(slot.view, T_model_ref * (T * pts[k]));
    if (!px)
      return false;
    const Eigen::Vector2d q = poscom::scaled_pixel(*px, scale);
    img[k] = {q.x() + slot.dx, q.y()};
  }
  const Hue hues[3] = {kAxisX, kAxisY, kAxisZ};
  for (int k = 1; k < 4; ++k)
    cv::arrowedLine(c.mat, img[0], img[k], c.colour(hues[k - 1]), c.thickness,
                    cv::LINE_AA);
  char label[80];
  g_snprintf(label, sizeof label, "%.2f mm %.2f px", p.rms_mm,
             p.reprojection_px);
  draw_label(c, label, to_point(img[0].x + 8, img[0].y + 20));
  return true;
}

static void draw_view(GstPoscomOverlay *self, const Canvas &c,
                      const ViewSlot &slot, const GstPoscomPoseMeta *poses,
                      const poscom::StereoModel *model, double axis_mm) {
  guint64 n_targets = 0, n_poses = 0;
  // No frame to draw in for poses relative to a target.
  std::optional<Eigen::Isometry3d> T_model_ref;
  if (poses && model)
    T_model_ref =
        poscom::model_from_reference(poscom::gstbridge::from_c(*poses), *model);
  for (guint k = 0; k < slot.dets->n_targets; ++k) {
    const GstPoscomTarget &t = slot.dets->targets[k];
    draw_target(c, t, slot.dx);
    ++n_targets;
    const GstPoscomPose *pose = nullptr;
    for (guint j = 0; poses && j < poses->n_poses; ++j)
      if (poses->poses[j].id == t.id)
        pose = &poses->poses[j];
    if (pose && T_model_ref &&
        draw_pose_3d(c, *model, *T_model_ref, *pose, slot, axis_mm))
      ++n_poses;
    else
      draw_axes_2d(c, t, slot.dx);
  }
  const guint64 n_unnamed = draw_unnamed_targets(c, *slot.dets, slot.dx);
  GST_OBJECT_LOCK(self);
  self->targets_drawn += n_targets;
  self->poses_drawn += n_poses;
  self->unnamed_drawn += n_unnamed;
  GST_OBJECT_UNLOCK(self);
}

static GstFlowReturn
gst_poscom_overlay_transform_frame_ip(GstVideoFilter *filter,
                                      GstVideoFrame *frame) {
  auto *self = GST_POSCOM_OVERLAY(filter);
  Canvas c;
  if (!make_canvas(frame, &c))
    return GST_FLOW_NOT_NEGOTIATED;
  GST_OBJECT_LOCK(self);
  const std::shared_ptr<const poscom::StereoModel> model = self->state->engine;
  const double axis_mm = self->axis_length_mm;
  c.thickness = self->line_width;
  c.font_scale = self->font_scale;
  c.text = self->draw_text;
  self->frames++;
  GST_OBJECT_UNLOCK(self);
  GstBuffer *buf = frame->buffer;
  const GstPoscomPoseMeta *poses = gst_buffer_get_poscom_pose_meta(buf);
  try {
    if (GstPoscomStereoMeta *s = gst_buffer_get_poscom_stereo_meta(buf)) {
      draw_view(self, c, {&s->views[0], 0, 0.0}, poses, model.get(), axis_mm);
      if (s->side_by_side)
        draw_view(self, c, {&s->views[1], 1, double(s->views[0].width)}, poses,
                  model.get(), axis_mm);
    } else if (GstPoscomDetectionMeta *d =
                   gst_buffer_get_poscom_detection_meta(buf)) {
      draw_view(self, c, {&d->detections, int(d->detections.view), 0.0}, poses,
                model.get(), axis_mm);
    }
  } catch (const std::exception &e) {
    GST_ELEMENT_ERROR(self, STREAM, FAILED, ("Drawing failed: %s", e.what()),
                      (nullptr));
    return GST_FLOW_ERROR;
  }
  return GST_FLOW_OK;
}

static gboolean gst_poscom_overlay_start(GstBaseTransform *trans) {
  auto *self = GST_POSCOM_OVERLAY(trans);
  const auto load = [self]() -> std::shared_ptr<const poscom::StereoModel> {
    const std::string path =
        locked_string(GST_OBJECT(self), &self->calibration);
    if (path.empty())
      return nullptr;
    return load_calibration(path.c_str(), "calibration");
  };
  return self->state->start(
      GST_ELEMENT(self), load,
      [self] {
        self->frames = self->targets_drawn = self->poses_drawn =
            self->unnamed_drawn = 0;
      },
      "calibration", "check the calibration property");
}

static void gst_poscom_overlay_set_property(GObject *object, guint prop_id,
                                            const GValue *value,
                                            GParamSpec *pspec) {
  auto *self = GST_POSCOM_OVERLAY(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_CALIBRATION:
    replace_string(&self->calibration, value);
    break;
  case PROP_AXIS_LENGTH_MM:
    self->axis_length_mm = g_value_get_double(value);
    break;
  case PROP_LINE_WIDTH:
    self->line_width = g_value_get_int(value);
    break;
  case PROP_FONT_SCALE:
    self->font_scale = g_value_get_double(value);
    break;
  case PROP_DRAW_TEXT:
    self->draw_text = g_value_get_boolean(value);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_poscom_overlay_get_property(GObject *object, guint prop_id,
                                            GValue *value, GParamSpec *pspec) {
  auto *self = GST_POSCOM_OVERLAY(object);
  GST_OBJECT_LOCK(self);
  switch (prop_id) {
  case PROP_CALIBRATION:
    g_value_set_string(value, self->calibration);
    break;
  case PROP_AXIS_LENGTH_MM:
    g_value_set_double(value, self->axis_length_mm);
    break;
  case PROP_LINE_WIDTH:
    g_value_set_int(value, self->line_width);
    break;
  case PROP_FONT_SCALE:
    g_value_set_double(value, self->font_scale);
    break;
  case PROP_DRAW_TEXT:
    g_value_set_boolean(value, self->draw_text);
    break;
  case PROP_FRAMES:
    g_value_set_uint64(value, self->frames);
    break;
  case PROP_TARGETS_DRAWN:
    g_value_set_uint64(value, self->targets_drawn);
    break;
  case PROP_POSES_DRAWN:
    g_value_set_uint64(value, self->poses_drawn);
    break;
  case PROP_UNNAMED_DRAWN:
    g_value_set_uint64(value, self->unnamed_drawn);
    break;
  default:
    G_OBJECT_WARN_INVALID_PROPERTY_ID(object, prop_id, pspec);
    break;
  }
  GST_OBJECT_UNLOCK(self);
}

static void gst_poscom_overlay_init(GstPoscomOverlay *self) {
  self->calibration = nullptr;
  self->axis_length_mm = DEFAULT_AXIS_LENGTH_MM;
  self->line_width = DEFAULT_LINE_WIDTH;
  self->font_scale = DEFAULT_FONT_SCALE;
  self->draw_text = DEFAULT_DRAW_TEXT;
  self->frames = self->targets_drawn = self->poses_drawn = self->unnamed_drawn =
      0;
  self->state = new GstPoscomOverlayState();
  gst_base_transform_set_in_place(GST_BASE_TRANSFORM(self), TRUE);
}

static void gst_poscom_overlay_finalize(GObject *object) {
  auto *self = GST_POSCOM_OVERLAY(object);
  g_free(self->calibration);
  delete self->state;
  G_OBJECT_CLASS(gst_poscom_overlay_parent_class)->finalize(object);
}

static void install_properties(GObjectClass *oc) {
  const auto rw = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                              GST_PARAM_MUTABLE_PLAYING);
  const auto ro = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  g_object_class_install_property(
      oc, PROP_CALIBRATION,
      g_param_spec_string("calibration", "Calibration",
                          "Stereo calibration: project pose axes "
                          "(empty: axes from the detection homography)",
                          nullptr,
                          GParamFlags(G_PARAM_READWRITE |
                                      G_PARAM_STATIC_STRINGS |
                                      GST_PARAM_MUTABLE_READY)));
  g_object_class_install_property(
      oc, PROP_AXIS_LENGTH_MM,
      g_param_spec_double("axis-length-mm", "Axis length",
                          "Length of the drawn pose axes (mm)", 1.0, 10000.0,
                          DEFAULT_AXIS_LENGTH_MM, rw));
  g_object_class_install_property(oc, PROP_LINE_WIDTH,
                                  g_param_spec_int("line-width", "Line width",
                                                   "Thickness of lines (px)", 1,
                                                   32, DEFAULT_LINE_WIDTH, rw));
  g_object_class_install_property(
      oc, PROP_FONT_SCALE,
      g_param_spec_double("font-scale", "Font scale",
                          "Size of labels (OpenCV font scale)", 0.1, 10.0,
                          DEFAULT_FONT_SCALE, rw));
  g_object_class_install_property(
      oc, PROP_DRAW_TEXT,
      g_param_spec_boolean("draw-text", "Draw text",
                           "Label ids, ratios and pose errors",
                           DEFAULT_DRAW_TEXT, rw));
  g_object_class_install_property(oc, PROP_FRAMES,
                                  g_param_spec_uint64("frames", "Frames",
                                                      "Frames annotated", 0,
                                                      G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_TARGETS_DRAWN,
      g_param_spec_uint64("targets-drawn", "Targets drawn",
                          "Targets drawn over all frames", 0, G_MAXUINT64, 0,
                          ro));
  g_object_class_install_property(
      oc, PROP_POSES_DRAWN,
      g_param_spec_uint64("poses-drawn", "Poses drawn",
                          "Pose axes projected through the "
                          "calibration over all frames",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_UNNAMED_DRAWN,
      g_param_spec_uint64("unnamed-drawn", "Unnamed targets drawn",
                          "Unidentified and saturated targets outlined over "
                          "all frames",
                          0, G_MAXUINT64, 0, ro));
}

static void gst_poscom_overlay_class_init(GstPoscomOverlayClass *klass) {
  auto *oc = G_OBJECT_CLASS(klass);
  auto *ec = GST_ELEMENT_CLASS(klass);
  auto *tc = GST_BASE_TRANSFORM_CLASS(klass);
  auto *vc = GST_VIDEO_FILTER_CLASS(klass);
  oc->set_property = gst_poscom_overlay_set_property;
  oc->get_property = gst_poscom_overlay_get_property;
  oc->finalize = gst_poscom_overlay_finalize;
  install_properties(oc);
  gst_element_class_add_static_pad_template(ec, &sink_template);
  gst_element_class_add_static_pad_template(ec, &src_template);
  gst_element_class_set_static_metadata(
      ec, "POSCOM overlay", "Filter/Effect/Video",
      "Draws detected targets, their ids and ratios, and pose axes",
      "POSCOM developers");
  tc->start = gst_poscom_overlay_start;
  vc->transform_frame_ip = gst_poscom_overlay_transform_frame_ip;
}
