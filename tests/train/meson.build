# GoogleTest programs of this area, one per file. The round trips render
# their test images; the library itself does not use the renderer.
train_test_deps = {
  'test_choose' : [],
  'test_print' : [],
  'test_probe' : [poscom_render_dep],
  'test_train' : [poscom_render_dep],
  'test_roundtrip' : [poscom_render_dep],
}
foreach t, deps : train_test_deps
  test(t, executable(t, t + '.cpp',
                     dependencies : [poscom_train_dep, gtest_dep] + deps,
                     include_directories : test_common_inc),
    env : test_env, suite : 'train', timeout : 600)
endforeach
