#include "gstposcomdetectproperties.h"

#include "gstposcomcommon.h"
#include "gstposcomdetect.h"

#include <gst/gst.h>

GType gst_poscom_response_mode_get_type(void) {
  static GType type = 0;
  static const GEnumValue values[] = {
      {GST_POSCOM_RESPONSE_AUTO,
       "Estimated from the targets in view, kept across frames", "auto"},
      {GST_POSCOM_RESPONSE_FIXED, "gamma, black-level and white-level as set",
       "fixed"},
      {0, nullptr, nullptr}};
  if (g_once_init_enter(&type))
    g_once_init_leave(&type,
                      g_enum_register_static("GstPoscomResponseMode", values));
  return type;
}

void gst_poscom_detect_install_properties(GObjectClass *oc) {
  const auto rw = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS |
                              GST_PARAM_MUTABLE_PLAYING);
  const auto ro = GParamFlags(G_PARAM_READABLE | G_PARAM_STATIC_STRINGS);
  g_object_class_install_property(
      oc, PROP_CATALOG,
      g_param_spec_string("catalog", "Catalog",
                          "Target catalog JSON file (empty: the thesis's "
                          "seven targets, table 4.3)",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_CALIBRATION,
      g_param_spec_string("calibration", "Calibration",
                          "Optional pinhole stereo calibration "
                          "(OpenCV YAML/JSON): edges are fitted undistorted",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_VIEW,
      g_param_spec_enum("view", "View",
                        "Which camera this stream is (picks the calibration's "
                        "camera and labels the meta)",
                        GST_TYPE_POSCOM_VIEW, DEFAULT_VIEW, rw));
  g_object_class_install_property(
      oc, PROP_RESPONSE,
      g_param_spec_enum("response", "Response",
                        "Camera response: estimated from the targets (a "
                        "target is named only once two ids in view fix it) "
                        "or as gamma / black-level / white-level say",
                        GST_TYPE_POSCOM_RESPONSE_MODE, DEFAULT_RESPONSE, rw));
  g_object_class_install_property(
      oc, PROP_RESPONSE_FILE,
      g_param_spec_string("response-file", "Response file",
                          "Camera response JSON file (poscom-train "
                          "--response-out): its gamma and black and white "
                          "levels are used; setting it selects response=fixed",
                          nullptr, rw));
  g_object_class_install_property(
      oc, PROP_GAMMA,
      g_param_spec_double("gamma", "Gamma",
                          "Camera response gamma (0.45 for video mode, 1 "
                          "linear); setting it selects response=fixed",
                          0.1, 10.0, DEFAULT_GAMMA, rw));
  g_object_class_install_property(
      oc, PROP_BLACK_LEVEL,
      g_param_spec_double("black-level", "Black level",
                          "Pixel value of no light (DN); setting it selects "
                          "response=fixed",
                          0.0, 65535.0, DEFAULT_BLACK_LEVEL, rw));
  g_object_class_install_property(
      oc, PROP_WHITE_LEVEL,
      g_param_spec_double("white-level", "White level",
                          "Pixel value of full scale (DN; 0 = "
                          "255 or 65535 by format); setting it selects "
                          "response=fixed (with auto, set response after it)",
                          0.0, 65535.0, DEFAULT_WHITE_LEVEL, rw));
  g_object_class_install_property(
      oc, PROP_SCAN_SPACING,
      g_param_spec_int(
          "scan-spacing", "Scan spacing",
          "Coarse search scans every n-th row "
          "and column (px): smaller finds smaller targets, larger is faster",
          1, 64, DEFAULT_SCAN_SPACING, rw));
  g_object_class_install_property(
      oc, PROP_MIN_GRADIENT,
      g_param_spec_double("min-gradient", "Minimum gradient",
                          "Smallest edge gradient of a seed "
                          "(linear intensity, full scale 1)",
                          0.0, 1.0, DEFAULT_MIN_GRADIENT, rw));
  g_object_class_install_property(
      oc, PROP_POST_MESSAGES,
      g_param_spec_boolean("post-messages", "Post messages",
                           "Post a poscom-detections element "
                           "message per frame (with pts and truncated)",
                           DEFAULT_POST_MESSAGES, rw));
  g_object_class_install_property(
      oc, PROP_PROCESSING_LATENCY,
      g_param_spec_int64(
          "processing-latency", "Processing latency",
          "Latency reported to the pipeline: the longest a frame may take "
          "here (ns; -1: from the frame size, covering the slowest frame "
          "measured)",
          -1, G_MAXINT64, DEFAULT_PROCESSING_LATENCY, rw));
  g_object_class_install_property(oc, PROP_FRAMES,
                                  g_param_spec_uint64("frames", "Frames",
                                                      "Frames analysed", 0,
                                                      G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_TARGETS,
      g_param_spec_uint64("targets", "Targets", "Targets found over all frames",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_REJECTIONS,
      g_param_spec_uint64("rejections", "Rejections",
                          "Target hypotheses rejected over all "
                          "frames",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_TRUNCATED_FRAMES,
      g_param_spec_uint64("truncated-frames", "Truncated frames",
                          "Frames whose detection hit a work bound (max graph "
                          "tests or hypotheses); their results may be "
                          "incomplete, never wrong",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_UNIDENTIFIED,
      g_param_spec_uint64("unidentified", "Unidentified",
                          "Targets found whose ratio names no id under the "
                          "response the evidence supports (never located)",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_SATURATED,
      g_param_spec_uint64("saturated", "Saturated",
                          "Targets whose white card clipped, over all frames "
                          "(found by shape, never named: lower exposure or "
                          "gain); a warning says so at most every 5 s",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_TRACKING,
      g_param_spec_boolean(
          "tracking", "Tracking",
          "Follow the targets from frame to frame: each is looked for only "
          "where it moved to, with the same verification and identification "
          "as a full detection; the whole frame is searched every "
          "full-scan-period frames and at once when a target is lost "
          "(false: every frame in full)",
          DEFAULT_TRACKING, rw));
  g_object_class_install_property(
      oc, PROP_FULL_SCAN_PERIOD,
      g_param_spec_int("full-scan-period", "Full scan period",
                       "With tracking, search the whole frame every this "
                       "many frames (new targets are found then, or sooner "
                       "where the frame changed); 1 = every frame",
                       1, 100000, DEFAULT_FULL_SCAN_PERIOD, rw));
  g_object_class_install_property(
      oc, PROP_THREADS,
      g_param_spec_int(
          "threads", "Threads",
          "Threads for one frame: the coarse search's bands of rows, the "
          "fine search's bands, the stripes' verification and, when "
          "tracking, the targets' regions run on this many cores (the same "
          "results for any number). The two views' detectors already run "
          "side by side, so more than 1 pays where cores are spare (a "
          "tracked 1280x1024 frame of seven targets: 3.2 ms on 1, 2.0 ms "
          "on 2)",
          1, 64, DEFAULT_THREADS, rw));
  g_object_class_install_property(
      oc, PROP_TRACKED_FRAMES,
      g_param_spec_uint64("tracked-frames", "Tracked frames",
                          "Frames detected in the targets' regions only", 0,
                          G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_FULL_SCAN_FRAMES,
      g_param_spec_uint64("full-scan-frames", "Full-scan frames",
                          "Frames searched in full (the first, periodic "
                          "scans, after a loss, and every frame without "
                          "tracking or before response=auto has an estimate)",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_DIM,
      g_param_spec_uint64("dim", "Dim",
                          "Targets found whose card was below 8 % of full "
                          "scale (linear), over all frames: more light or "
                          "exposure gives steadier ids and vertices",
                          0, G_MAXUINT64, 0, ro));
  g_object_class_install_property(
      oc, PROP_ESTIMATED_GAMMA,
      g_param_spec_double("estimated-gamma", "Estimated gamma",
                          "response=auto: the camera gamma estimated from the "
                          "targets (the start value until established)",
                          0.0, 10.0, DEFAULT_GAMMA, ro));
  g_object_class_install_property(
      oc, PROP_ESTIMATED_BLACK_LEVEL,
      g_param_spec_double("estimated-black-level", "Estimated black level",
                          "response=auto: the black level estimated (DN)", 0.0,
                          65535.0, DEFAULT_BLACK_LEVEL, ro));
  g_object_class_install_property(
      oc, PROP_RESPONSE_ESTABLISHED,
      g_param_spec_boolean("response-established", "Response established",
                           "response=auto: a frame with two or more ids in "
                           "view has fixed the response",
                           FALSE, ro));
  g_object_class_install_property(
      oc, PROP_LAST_DETECT_MS,
      g_param_spec_double("last-detect-ms", "Last detection time",
                          "Time the detector took on "
                          "the last frame (ms)",
                          0.0, G_MAXDOUBLE, 0.0, ro));
}
