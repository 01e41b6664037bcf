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
# Several rigs in one cell frame: rendered rigs, detected, located, fused.
test('test_pose_fusion', executable('test_pose_fusion', 'test_pose_fusion.cpp',
    dependencies : [poscom_dep, gtest_dep], include_directories : test_common_inc),
  env : test_env, suite : 'cell', timeout : 120)
# poscom-fuse from files and through a real mosquitto (built with
# libmosquitto).
if is_variable('poscom_fuse_exe')
  test('test_fuse_tool', executable('test_fuse_tool', 'test_fuse_tool.cpp',
      dependencies : [poscom_dep, gtest_dep, mosquitto_dep,
                      dependency('glib-2.0')],
      include_directories : test_common_inc),
    env : test_env, suite : 'cell', timeout : 120, depends : poscom_fuse_exe,
    is_parallel : false)
endif
if is_variable('poscom_fuse_exe')
  # 10 rigs x 7 targets x 60 fps through mosquitto into poscom-fuse
  # (`meson test --benchmark bench_fuse`).
  benchmark('bench_fuse', executable('bench_fuse', 'bench_fuse.cpp',
      dependencies : [poscom_dep, mosquitto_dep, dependency('glib-2.0')],
      include_directories : test_common_inc),
    env : test_env, suite : 'cell', timeout : 300, depends : poscom_fuse_exe)
endif
