# libgstposcom-1.0: the public metadata API (C, shared, installed) and the
# internal C++ bridge between its structs and libposcom's types.
pkgconfig = import('pkgconfig')

gstposcom_inc = include_directories('..')
gstposcom_args = ['-DBUILDING_GST_POSCOM', '-DG_LOG_DOMAIN="GstPoscom"']

gstposcom_headers = files(
  'poscom/poscom-prelude.h',
  'poscom/poscom.h',
  'poscom/gstposcomdetectionmeta.h',
  'poscom/gstposcomstereometa.h',
  'poscom/gstposcomposemeta.h',
)

# The bridge is compiled into both the shared library and the plugin, hidden
# in each, so libposcom's C++ types never become public ABI.
gstposcom_bridge = static_library('gstposcom_bridge',
  'poscom/poscom-bridge.cpp',
  include_directories : gstposcom_inc,
  dependencies : [gst_dep, poscom_core_dep],
  cpp_args : gstposcom_args,
  gnu_symbol_visibility : 'hidden',
  pic : true)
gstposcom_bridge_dep = declare_dependency(link_with : gstposcom_bridge,
  include_directories : gstposcom_inc, dependencies : [gst_dep, poscom_core_dep])

libgstposcom = shared_library('gstposcom-1.0',
  'poscom/gstposcomdetectionmeta.cpp',
  'poscom/gstposcomstereometa.cpp',
  'poscom/gstposcomposemeta.cpp',
  include_directories : gstposcom_inc,
  dependencies : [gst_dep, gstvideo_dep, gstposcom_bridge_dep, json_dep],
  cpp_args : gstposcom_args,
  gnu_symbol_visibility : 'hidden',
  # libposcom is static: keep its symbols out of our ABI.
  link_args : cxx.get_supported_link_arguments('-Wl,--exclude-libs,ALL'),
  version : '0.1.0',
  soversion : '0',
  install : true)

install_headers(gstposcom_headers, subdir : 'gstreamer-1.0/gst/poscom')

pkgconfig.generate(libgstposcom,
  name : 'gstreamer-poscom-1.0',
  filebase : 'gstreamer-poscom-1.0',
  description : 'POSCOM stereo target metadata for GStreamer',
  subdirs : 'gstreamer-1.0',
  requires : ['gstreamer-1.0', 'gstreamer-video-1.0'])

gstposcom_dep = declare_dependency(link_with : libgstposcom,
  include_directories : gstposcom_inc, dependencies : [gst_dep, gstvideo_dep])
