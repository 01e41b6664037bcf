# The tools and their helper library (tools/common): command lines, help
# texts, error handling (bad arguments and bad files), image reading, the
# table 5.1 experiment.
tools_test_deps = {
  'test_tool_cli' : [poscom_tools_dep],
  'test_image_io' : [poscom_tools_dep],
  'test_table51' : [poscom_tools_dep],
  'test_tool_errors' : [poscom_core_dep],
  'test_locate_sequence' : [poscom_render_dep],
}
foreach t, deps : tools_test_deps
  test(t, executable(t, t + '.cpp', dependencies : deps + [gtest_dep],
                     include_directories : test_common_inc),
    env : test_env, suite : 'tools', timeout : 600)
endforeach
