# Sources of this area (each file one idea); lib/meson.build makes the
# library.
poscom_core_sources = files(
  'board.cpp',
  'catalog.cpp',
  'facing_pose.cpp',
  'gray_image.cpp',
  'json_lines.cpp',
  'pose_line_reader.cpp',
  'pinhole.cpp',
  'reference_frame.cpp',
  'target.cpp',
  'worker_pool.cpp',
)
poscom_core_deps = []
