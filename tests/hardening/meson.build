# The tools' error handling: every tool, bad arguments and bad files.
test('test_tool_errors', executable('test_tool_errors', 'test_tool_errors.cpp',
                                    dependencies : [poscom_core_dep, gtest_dep],
                                    include_directories : test_common_inc),
  env : test_env, suite : 'hardening', timeout : 600)
