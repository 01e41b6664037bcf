# The GStreamer plugin `poscom`: built into <build>/plugins so that tests and
# the pipelines find it through GST_PLUGIN_PATH.
gstposcom_plugin = shared_module('gstposcom',
  'plugin.cpp',
  'gstposcomcommon.cpp',
  'gstposcomdetect.cpp',
  'gstposcomstereo.cpp',
  'gstposcomlocate.cpp',
  'gstposcomoverlay.cpp',
  'gstposcomjson.cpp',
  include_directories : gstposcom_inc,
  dependencies : [gst_dep, gstbase_dep, gstvideo_dep, gstposcom_dep,
                  gstposcom_bridge_dep, poscom_dep],
  cpp_args : ['-DPOSCOM_VERSION="@0@"'.format(meson.project_version()),
              '-DPOSCOM_PACKAGE_ORIGIN="@0@"'.format(get_option('package-origin')),
              '-DG_LOG_DOMAIN="GstPoscom"'],
  gnu_symbol_visibility : 'hidden',
  install : true,
  install_dir : get_option('libdir') / 'gstreamer-1.0')
