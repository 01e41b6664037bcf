// The `poscom` plugin: registers every element.
#include "gstposcomdetect.h"
#include "gstposcomjson.h"
#include "gstposcomlocate.h"
#include "gstposcomoverlay.h"
#include "gstposcomstereo.h"
#ifdef POSCOM_HAVE_MOSQUITTO
#include "gstposcompublish.h"
#endif

#ifndef PACKAGE
#define PACKAGE "poscom"
#endif

static gboolean plugin_init(GstPlugin *plugin) {
  gboolean ok = FALSE;
  ok |= GST_ELEMENT_REGISTER(poscomdetect, plugin);
  ok |= GST_ELEMENT_REGISTER(poscomstereo, plugin);
  ok |= GST_ELEMENT_REGISTER(poscomlocate, plugin);
  ok |= GST_ELEMENT_REGISTER(poscomoverlay, plugin);
  ok |= GST_ELEMENT_REGISTER(poscomjson, plugin);
#ifdef POSCOM_HAVE_MOSQUITTO
  ok |= GST_ELEMENT_REGISTER(poscompublish, plugin);
#endif
  return ok;
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, poscom,
                  "POSCOM: stereo pose of two-stripe targets", plugin_init,
                  POSCOM_VERSION, "LGPL", "POSCOM", POSCOM_PACKAGE_ORIGIN)
