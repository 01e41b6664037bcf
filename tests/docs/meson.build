# The user guide as a test: tests/docs/test_guide.sh runs the ```sh blocks of
# docs/guide.md on a rendered cell. Its gst-launch steps load only our plugin
# and the GStreamer plugins tests/gst links for its tests (gst_test_plugins),
# so the result does not depend on what else the machine has installed.
if is_variable('gst_test_plugin_dir')
  docs_env = environment()
  docs_env.set('POSCOM_SOURCE_DIR', meson.project_source_root())
  docs_env.set('POSCOM_BUILD_DIR', meson.project_build_root())
  docs_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
  docs_env.set('GST_PLUGIN_PATH_1_0',
    meson.project_build_root() / 'plugins' + ':' + gst_test_plugin_dir)
  docs_env.set('GST_REGISTRY_1_0',
    meson.project_build_root() / 'tests' / 'registry-docs.bin')
  foreach k, v : sanitizer_env
    docs_env.set(k, v)
  endforeach
  if sanitize.contains('address')
    # As tests/gst: gst-launch-1.0 through the wrapper that preloads ASan.
    docs_env.set('GST_REGISTRY_FORK', 'no')
    docs_env.set('POSCOM_ASAN_RUNTIME', asan_runtime)
    docs_env.set('G_SLICE', 'always-malloc')
    docs_env.prepend('PATH', meson.project_source_root() / 'tests' / 'sanitizer')
  endif
  # `meson test` builds every default target first, the tools included.
  test('test_guide', find_program('test_guide.sh'), env : docs_env, suite : 'docs',
    timeout : 180, depends : [gstposcom_plugin, gst_test_plugins])
endif

# The example files of the reference pages (catalog, calibration) load, and
# the board example renders and calibrates 20 pairs (~5 s; 6x under ASan).
test('test_doc_examples', find_program('test_doc_examples.sh'), suite : 'docs',
  env : test_env, timeout : 180)
