# GoogleTest programs of this area, one per file.
foreach t : ['test_handeye', 'test_station_files', 'test_handeye_tool']
  test(t, executable(t, t + '.cpp', dependencies : [poscom_cell_dep, gtest_dep],
                     include_directories : test_common_inc),
    env : test_env, suite : 'cell', timeout : 60)
endforeach
# The project's solver against OpenCV's seven hand-eye methods on the same
# simulated stations (prints figures; `meson test --benchmark bench_handeye`).
benchmark('bench_handeye', executable('bench_handeye', 'bench_handeye.cpp',
  dependencies : [poscom_cell_dep]), suite : 'cell', timeout : 300)
