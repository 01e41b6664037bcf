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

# GstPoscom-1.0.gir / .typelib: the metas from Python (python3-gi) and other
# GI languages. The scanner reads the C headers and runs a C dumper linked
# against the library; in sanitizer or fuzzing builds that dumper would need
# the instrumented runtime, so introspection is off there unless enabled.
gir_req = get_option('introspection').disable_auto_if(
  get_option('b_sanitize') != 'none' or get_option('fuzzing'))
gir_dep = dependency('gobject-introspection-1.0', required : gir_req)
gstposcom_gir = []
if gir_dep.found() and add_languages('c', required : gir_req, native : false)
  gnome = import('gnome')
  gstposcom_gir = gnome.generate_gir(libgstposcom,
    sources : gstposcom_headers,
    namespace : 'GstPoscom',
    nsversion : '1.0',
    identifier_prefix : 'Gst',
    symbol_prefix : 'gst',
    export_packages : 'gstreamer-poscom-1.0',
    includes : ['Gst-1.0', 'GstVideo-1.0'],
    header : 'gst/poscom/poscom.h',
    dependencies : [gst_dep, gstvideo_dep],
    # As GStreamer's own GIRs: the dumper initialises GStreamer without
    # scanning any plugin registry.
    extra_args : ['--quiet',
      '--add-init-section=extern void gst_init(gint*,gchar**);' +
      'g_setenv("GST_REGISTRY_DISABLE", "yes", TRUE);' +
      'g_setenv("GST_PLUGIN_SYSTEM_PATH_1_0", "", TRUE);' +
      'g_setenv("GST_PLUGIN_PATH_1_0", "", TRUE);' +
      'gst_init(NULL,NULL);'],
    install : true)
endif
