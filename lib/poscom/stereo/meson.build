# Sources of this area (each file one idea) and the areas it uses;
# lib/meson.build makes the library.
poscom_stereo_sources = files(
  'calibration_io.cpp',
  'board_calibration.cpp',
  'board_grid_lines.cpp',
  'calibration_report.cpp',
  'camera_fit.cpp',
  'collect.cpp',
  'correspondences.cpp',
  'dlt_calibration.cpp',
  'dlt_model.cpp',
  'file_storage_fields.cpp',
  'file_storage_open.cpp',
  'foreign_calibration.cpp',
  'locator.cpp',
  'pinhole_calibration.cpp',
  'pinhole_model.cpp',
  'pose_continuity.cpp',
  'pose_fit.cpp',
  'relative_poses.cpp',
  'rig_placement.cpp',
  'stereo_match.cpp',
  'stereo_model.cpp',
  'world_map.cpp',
)
poscom_stereo_deps = [poscom_core_dep]
