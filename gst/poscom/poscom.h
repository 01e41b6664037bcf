/* libgstposcom-1.0: metadata of the POSCOM elements (detections of one view,
 * stereo pairs, 6-DoF poses), their JSON-lines form and GstStructure form.
 * Include this one header from applications. */
#pragma once

#include <gst/poscom/gstposcomdetectionmeta.h>
#include <gst/poscom/gstposcomposemeta.h>
#include <gst/poscom/gstposcomstereometa.h>
#include <gst/poscom/poscom-prelude.h>
