# Test suites per area; each area adds GoogleTest programs with poscom_test().
test_env = environment()
test_env.set('POSCOM_SHARED_DIR', shared_dir)
test_env.set('POSCOM_PHOTO_DIR', photo_dir)
test_env.set('POSCOM_SOURCE_DIR', meson.project_source_root())
test_env.set('POSCOM_BUILD_DIR', meson.project_build_root())
test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
test_env.set('GST_PLUGIN_PATH_1_0', meson.project_build_root() / 'plugins')
test_env.set('GST_REGISTRY_1_0', meson.project_build_root() / 'tests' / 'registry.bin')

test_common_inc = include_directories('.')
subdir('core')
subdir('render')
subdir('detect')
subdir('stereo')
subdir('train')
subdir('fuzz')
if fs.exists('hardening/meson.build')
  subdir('hardening')
endif
if fs.exists('gst/meson.build') and gst_dep.found() and gstcheck_dep.found()
  subdir('gst')
endif
