# GoogleTest programs of this area, one per file.
foreach t : ['test_render_geometry', 'test_default_cell', 'test_render_conditions',
           'test_polygon_clip', 'test_truth_files', 'test_board_render']
  test(t, executable(t, t + '.cpp', dependencies : [poscom_render_dep, gtest_dep], include_directories : test_common_inc),
    env : test_env, suite : 'render', timeout : 600)
endforeach
# Benchmark program (prints figures; not a test).
executable('bench_render', 'bench_render.cpp', dependencies : [poscom_render_dep])
