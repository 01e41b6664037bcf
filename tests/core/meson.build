# GoogleTest programs of this area, one per file.
foreach t : ['test_target', 'test_catalog', 'test_pinhole', 'test_json_lines', 'test_pose_line_reader', 'test_reference_frame', 'test_worker_pool']
  test(t, executable(t, t + '.cpp', dependencies : [poscom_core_dep, gtest_dep], include_directories : test_common_inc),
    env : test_env, suite : 'core', timeout : 600)
endforeach
