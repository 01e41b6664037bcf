# GoogleTest programs of this area, one per file.
# Geometry, Locator checks and bad files need only the stereo library;
# end-to-end tests also render and detect.
stereo_test_deps = {
  'test_models' : [poscom_stereo_dep],
  'test_calibration' : [poscom_stereo_dep],
  'test_locator' : [poscom_stereo_dep],
  'test_locator_checks' : [poscom_stereo_dep],
  'test_bad_files' : [poscom_stereo_dep],
  'test_foreign_calibration' : [poscom_stereo_dep],
  'test_end_to_end' : [poscom_dep],
  'test_continuity' : [poscom_dep],
  'test_pose_covariance' : [poscom_dep],
  'test_board_calibration' : [poscom_dep],
  'test_marked_poses' : [poscom_dep],
}
foreach t, deps : stereo_test_deps
  test(t, executable(t, t + '.cpp', dependencies : deps + [gtest_dep],
                     include_directories : test_common_inc),
    env : test_env, suite : 'stereo', timeout : 600)
endforeach
