# examples/print_poses.py on a rendered sequence: the poses it reads from
# GstPoscomPoseMeta through the GstPoscom-1.0 typelib (python3-gi) against
# the renderer's truth. Skipped (77) only without introspection: no typelib
# built, or no python3 with the gi module (Debian's python3-gi serves
# /usr/bin/python3, which need not be the first python3 on PATH).
pymod = import('python')
python_gi = pymod.find_installation('python3', modules : ['gi'], required : false)
if not python_gi.found()
  python_gi = pymod.find_installation('/usr/bin/python3', modules : ['gi'],
                                      required : false)
endif
gi_missing = ''
if not is_variable('gstposcom_gir') or gstposcom_gir.length() == 0
  gi_missing = 'built without introspection (-Dintrospection, gobject-introspection and libgirepository1.0-dev)'
elif not python_gi.found()
  gi_missing = 'no python3 with the gi module (python3-gi)'
endif

py_test_env = environment()
py_test_env.set('POSCOM_SOURCE_DIR', meson.project_source_root())
py_test_env.set('POSCOM_BUILD_DIR', meson.project_build_root())
py_test_env.set('POSCOM_GI_MISSING', gi_missing)
py_test_env.set('GST_PLUGIN_SYSTEM_PATH_1_0', '')
py_test_env.set('GST_PLUGIN_PATH_1_0',
  meson.project_build_root() / 'plugins' + ':' + gst_test_plugin_dir)
py_test_env.set('GST_REGISTRY_1_0',
  meson.project_build_root() / 'tests' / 'registry-python.bin')
py_test_env.set('GI_TYPELIB_PATH', meson.project_build_root() / 'gst')
py_test_env.prepend('LD_LIBRARY_PATH', meson.project_build_root() / 'gst')

py_test_depends = [gstposcom_plugin, gst_test_plugins, libgstposcom]
if gi_missing == ''
  py_test_depends += gstposcom_gir
endif
test('test_print_poses',
  python_gi.found() ? python_gi : find_program('python3'),
  args : [files('test_print_poses.py')],
  env : py_test_env, suite : ['gst', 'python'], timeout : 120,
  depends : py_test_depends, is_parallel : false)
