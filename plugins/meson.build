# The GStreamer plugin `poscom`: built into <build>/plugins so that tests and
# the pipelines find it through GST_PLUGIN_PATH.
# poscompublish (poses to MQTT) is built when libmosquitto is found.
mosquitto_dep = dependency('libmosquitto', version : '>= 2.0', required : false)
publish_sources = mosquitto_dep.found() ? ['gstposcompublish.cpp',
  'gstposcompublishconnection.cpp', 'gstposcompublishtopics.cpp',
  'gstposcommqtt.cpp'] : []
gstposcom_plugin = shared_module('gstposcom',
  'plugin.cpp',
  'gstposcomcommon.cpp',
  'gstposcomdetect.cpp',
  'gstposcomdetectengine.cpp',
  'gstposcomdetectframe.cpp',
  'gstposcomdetectmessages.cpp',
  'gstposcomdetectproperties.cpp',
  'gstposcomstereo.cpp',
  'gstposcomstereopairing.cpp',
  'gstposcomsidebyside.cpp',
  'gstposcomlocate.cpp',
  'gstposcomlocateengine.cpp',
  'gstposcomoverlay.cpp',
  'gstposcomjson.cpp',
  publish_sources,
  include_directories : gstposcom_inc,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, gstposcom_dep,
                  gstposcom_bridge_dep, poscom_dep, mosquitto_dep, json_dep],
  cpp_args : ['-DPOSCOM_VERSION="@0@"'.format(meson.project_version()),
              '-DPOSCOM_PACKAGE_ORIGIN="@0@"'.format(get_option('package-origin')),
              '-DG_LOG_DOMAIN="GstPoscom"',
              mosquitto_dep.found() ? '-DPOSCOM_HAVE_MOSQUITTO=1' : []],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : get_option('libdir') / 'gstreamer-1.0')

# `meson devenv -C <build>` finds the plugin (examples/README.md).
plugin_devenv = environment()
plugin_devenv.prepend('GST_PLUGIN_PATH_1_0', meson.current_build_dir())
meson.add_devenv(plugin_devenv)
