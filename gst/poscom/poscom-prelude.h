/* Export macro of libgstposcom-1.0: the library is built with hidden
 * visibility, so only what is marked GST_POSCOM_API is public. */
#pragma once

#include <gst/gst.h>

#ifndef GST_POSCOM_API
#ifdef BUILDING_GST_POSCOM
#define GST_POSCOM_API GST_API_EXPORT
#else
#define GST_POSCOM_API GST_API_IMPORT
#endif
#endif
