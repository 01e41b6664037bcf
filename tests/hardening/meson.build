# Hardening tests: bad files for every parser, the Locator's publication
# checks on corrupted detections, the tools' error handling. One GoogleTest
# program per file, built when the file exists.
hardening_test_deps = {
  'test_bad_files' : [poscom_stereo_dep],
  'test_locator_checks' : [poscom_stereo_dep],
  'test_tool_errors' : [poscom_core_dep],
}
foreach t, deps : hardening_test_deps
  if fs.exists(t + '.cpp')
    test(t, executable(t, t + '.cpp', dependencies : deps + [gtest_dep],
                       include_directories : test_common_inc),
      env : test_env, suite : 'hardening', timeout : 600)
  endif
endforeach
