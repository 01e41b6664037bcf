// Small helpers to build GstStructure fields; internal to the library.
#pragma once

#include <gst/gst.h>

namespace poscom::gstbridge {

/// A GstValueArray of doubles, set on `s` as field `name`.
inline void set_double_array(GstStructure *s, const char *name,
                             const double *values, int n) {
  GValue arr = G_VALUE_INIT;
  gst_value_array_init(&arr, n);
  for (int i = 0; i < n; ++i) {
    GValue v = G_VALUE_INIT;
    g_value_init(&v, G_TYPE_DOUBLE);
    g_value_set_double(&v, values[i]);
    gst_value_array_append_and_take_value(&arr, &v);
  }
  gst_structure_take_value(s, name, &arr);
}

/// Append a structure (taken) to a GstValueArray.
inline void append_structure(GValue *arr, GstStructure *item) {
  GValue v = G_VALUE_INIT;
  g_value_init(&v, GST_TYPE_STRUCTURE);
  g_value_take_boxed(&v, item);
  gst_value_array_append_and_take_value(arr, &v);
}

} // namespace poscom::gstbridge
