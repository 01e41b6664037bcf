// poscomdetect's properties: ids, defaults and their installation (one
// place for what gst-inspect-1.0 shows). The element is gstposcomdetect.cpp.
#pragma once

#include "gstposcomdetect.h"
#include "poscom/detect/detector.h"
#include "poscom/detect/tracker.h"

#include <glib-object.h>

enum {
  PROP_0,
  PROP_CATALOG,
  PROP_CALIBRATION,
  PROP_VIEW,
  PROP_RESPONSE,
  PROP_GAMMA,
  PROP_BLACK_LEVEL,
  PROP_WHITE_LEVEL,
  PROP_SCAN_SPACING,
  PROP_MIN_GRADIENT,
  PROP_POST_MESSAGES,
  PROP_FRAMES,
  PROP_TARGETS,
  PROP_REJECTIONS,
  PROP_TRUNCATED_FRAMES,
  PROP_LAST_DETECT_MS,
  PROP_PROCESSING_LATENCY,
  PROP_UNIDENTIFIED,
  PROP_ESTIMATED_GAMMA,
  PROP_ESTIMATED_BLACK_LEVEL,
  PROP_RESPONSE_ESTABLISHED,
  PROP_SATURATED,
  PROP_DIM,
  PROP_RESPONSE_FILE,
  PROP_TRACKING,
  PROP_FULL_SCAN_PERIOD,
  PROP_TRACKED_FRAMES,
  PROP_FULL_SCAN_FRAMES,
  PROP_THREADS,
};

#define DEFAULT_VIEW GST_POSCOM_VIEW_LEFT
#define DEFAULT_RESPONSE GST_POSCOM_RESPONSE_AUTO
#define DEFAULT_GAMMA (poscom::CameraResponse{}.gamma)
#define DEFAULT_BLACK_LEVEL (poscom::CameraResponse{}.black_level_dn)
#define DEFAULT_WHITE_LEVEL (poscom::CameraResponse{}.white_level_dn)
#define DEFAULT_SCAN_SPACING (poscom::DetectorOptions{}.scan_spacing_px)
#define DEFAULT_MIN_GRADIENT (poscom::DetectorOptions{}.min_gradient)
#define DEFAULT_POST_MESSAGES FALSE
#define DEFAULT_PROCESSING_LATENCY (-1)
#define DEFAULT_TRACKING TRUE
#define DEFAULT_FULL_SCAN_PERIOD (poscom::TrackerOptions{}.full_scan_period)
#define DEFAULT_THREADS (poscom::DetectorOptions{}.threads)

/// Installs every property of poscomdetect on its class.
void gst_poscom_detect_install_properties(GObjectClass *oc);
