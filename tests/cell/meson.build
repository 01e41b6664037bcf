# GoogleTest programs of this area: one per file, built when the file exists.
foreach t : ['test_handeye', 'test_station_files', 'test_robot_arm', 'test_handeye_tool']
  if fs.exists(t + '.cpp')
    test(t, executable(t, t + '.cpp', dependencies : [poscom_cell_dep, gtest_dep],
                       include_directories : test_common_inc),
      env : test_env, suite : 'cell', timeout : 60)
  endif
endforeach
# The project's solver against OpenCV's seven hand-eye methods on the same
# simulated stations (prints figures; `meson test --benchmark bench_handeye`).
if fs.exists('bench_handeye.cpp')
  benchmark('bench_handeye', executable('bench_handeye', 'bench_handeye.cpp',
    dependencies : [poscom_cell_dep]), suite : 'cell', timeout : 300)
endif
