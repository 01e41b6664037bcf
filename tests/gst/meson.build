# GStreamer element and pipeline tests (GstHarness). The plugin must be in
# <build>/plugins, where test_env points GST_PLUGIN_PATH_1_0.
# The tests see exactly two folders: ours and <build>/tests/gst/plugins,
# which links the GStreamer plugins they use and nothing else (a machine
# with gstreamer1.0-plugins-bad or -opencv installed must give the same
# results; test_plugin_isolation checks the registry for it).
gst_system_plugins = gst_dep.get_variable(pkgconfig : 'pluginsdir')
gst_used_plugins = [
  'coreelements', 'coretracers', 'app', 'videoconvertscale', 'videorate',
  'videotestsrc', 'png', 'multifile', 'vpx', 'matroska', 'playback',
  'typefindfunctions', 'udp', 'rtp', 'tcp', 'rtsp', 'rtpmanager', 'jpeg',
  # named by pipelines/live.sh, whose launch line test_pipelines parses
  'video4linux2', 'autodetect',
]
gst_test_plugin_dir = meson.current_build_dir() / 'plugins'
gst_test_plugins = custom_target('gst-test-plugins',
  output : 'plugins.stamp',
  command : [files('plugin-dir.sh'), gst_system_plugins, gst_test_plugin_dir,
             '@OUTPUT@'] + gst_used_plugins,
  build_by_default : true)
gst_test_env = environment()
gst_test_env.set('POSCOM_PHOTO_DIR', photo_dir)
gst_test_env.set('POSCOM_SOURCE_DIR', meson.project_source_root())
gst_test_env.set('POSCOM_BUILD_DIR', meson.project_build_root())
gst_test_env.set('POSCOM_TEST_PLUGINS', ' '.join(gst_used_plugins))
gst_test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
gst_test_env.set('GST_PLUGIN_PATH_1_0',
  meson.project_build_root() / 'plugins' + ':' + gst_test_plugin_dir)
gst_test_env.set('GST_REGISTRY_1_0',
  meson.project_build_root() / 'tests' / 'registry-gst.bin')
foreach k, v : sanitizer_env
  gst_test_env.set(k, v)
endforeach
if sanitize.contains('address')
  # Our plugin is instrumented; GStreamer's programs are not. The test
  # programs scan the registry in-process (gst-plugin-scanner could not load
  # the plugin), and gst-launch-1.0 runs through a wrapper that preloads the
  # ASan runtime (tests/sanitizer/gst-launch-1.0).
  asan_runtime = run_command(cxx.cmd_array() + ['-print-file-name=libclang_rt.asan-x86_64.so'],
                             check : true).stdout().strip()
  gst_test_env.set('GST_REGISTRY_FORK', 'no')
  gst_test_env.set('POSCOM_ASAN_RUNTIME', asan_runtime)
  # GLib's slice allocator hides GstBuffer structs from ASan: use malloc.
  gst_test_env.set('G_SLICE', 'always-malloc')
  gst_test_env.prepend('PATH', meson.project_source_root() / 'tests' / 'sanitizer')
endif

gstapp_dep = dependency('gstreamer-app-1.0', version : '>= 1.22')
gst_test_deps = [gstposcom_dep, gstposcom_bridge_dep, gstcheck_dep, gstvideo_dep, gstbase_dep,
                 gstapp_dep, poscom_dep, gtest_dep, json_dep]
foreach t : ['test_meta', 'test_detect', 'test_stereo', 'test_locate',
             'test_json', 'test_overlay', 'test_pipelines',
             'test_stream_faults', 'test_hardening', 'test_plugin_isolation',
             'test_live', 'test_calibration_files', 'test_table51_pipeline']
  test(t, executable(t, t + '.cpp', dependencies : gst_test_deps,
                     include_directories : [test_common_inc, gstposcom_inc]),
    env : gst_test_env, suite : 'gst', timeout : 300,
    depends : [gstposcom_plugin, gst_test_plugins], is_parallel : false)
endforeach

benchmark('bench_pipeline', executable('bench_pipeline', 'bench_pipeline.cpp',
    dependencies : gst_test_deps,
    include_directories : [test_common_inc, gstposcom_inc]),
  env : gst_test_env, suite : 'gst', timeout : 600,
  depends : [gstposcom_plugin, gst_test_plugins])

# poscompublish and poscom-serve against a real broker (mosquitto) and an
# RTSP client; built with the element (libmosquitto found).
if is_variable('mosquitto_dep') and mosquitto_dep.found()
  publish_depends = [gstposcom_plugin, gst_test_plugins]
  if is_variable('poscom_serve_exe')
    publish_depends += poscom_serve_exe
  endif
  test('test_publish', executable('test_publish', 'test_publish.cpp',
                       dependencies : gst_test_deps + [mosquitto_dep],
                       include_directories : [test_common_inc, gstposcom_inc]),
    env : gst_test_env, suite : 'gst', timeout : 300,
    depends : publish_depends, is_parallel : false)
  benchmark('bench_publish', executable('bench_publish', 'bench_publish.cpp',
      dependencies : gst_test_deps + [mosquitto_dep],
      include_directories : [test_common_inc, gstposcom_inc]),
    env : gst_test_env, suite : 'gst', timeout : 600,
    depends : [gstposcom_plugin, gst_test_plugins])
endif

# The public headers are C: compile one test as C99.
if add_languages('c', required : false, native : false)
  test('test_c_api', executable('test_c_api', 'test_c_api.c',
      dependencies : [gstposcom_dep],
      c_args : ['-std=c99', '-Wpedantic']),
    env : gst_test_env, suite : 'gst', depends : gst_test_plugins)
endif

# Soak: 10^5 stereo frames by hand (`soak --frames 100000`); a short run as a
# test that fails when resident memory grows.
soak_exe = executable('soak', 'soak.cpp',
    dependencies : gst_test_deps + [gstapp_dep],
    include_directories : [test_common_inc, gstposcom_inc])
# Under the sanitizers a frame costs ~30x more and LeakSanitizer checks
# every allocation at exit, so fewer frames say as much.
soak_args = get_option('b_sanitize') == 'none' ? ['--frames', '2000', '--warmup', '500'] : ['--frames', '600', '--warmup', '200']
test('soak_short', soak_exe,
  args : soak_args + ['--max-growth-kb', '2048'],
  env : gst_test_env, suite : 'gst', timeout : 300,
  depends : [gstposcom_plugin, gst_test_plugins], is_parallel : false)

