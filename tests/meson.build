# Test suites per area; each area makes one GoogleTest program per file.
test_env = environment()
test_env.set('POSCOM_PHOTO_DIR', photo_dir)
test_env.set('POSCOM_SOURCE_DIR', meson.project_source_root())
test_env.set('POSCOM_BUILD_DIR', meson.project_build_root())
test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
test_env.set('GST_PLUGIN_PATH_1_0', meson.project_build_root() / 'plugins')
test_env.set('GST_REGISTRY_1_0', meson.project_build_root() / 'tests' / 'registry.bin')

# Sanitizer builds (-Db_sanitize=...): UBSan stops at its first finding (by
# default it reports and goes on, and the test would pass); suppressions
# hold third-party code only. The GStreamer tests add more (tests/gst).
sanitize = get_option('b_sanitize')
sanitizer_env = {}
if sanitize != 'none'
  supp = meson.current_source_dir() / 'sanitizer'
  sanitizer_env = {
    'UBSAN_OPTIONS' : 'halt_on_error=1:abort_on_error=1:print_stacktrace=1:suppressions=' + supp / 'ubsan.supp',
    'LSAN_OPTIONS' : 'print_suppressions=0:suppressions=' + supp / 'lsan.supp',
  }
  foreach k, v : sanitizer_env
    test_env.set(k, v)
  endforeach
endif

test_common_inc = include_directories('.')
subdir('core')
subdir('render')
subdir('detect')
subdir('stereo')
subdir('train')
subdir('tools')
subdir('cell')
subdir('fuzz')
if gst_dep.found() and gstcheck_dep.found()
  subdir('gst')
  subdir('python')
endif
subdir('docs')
