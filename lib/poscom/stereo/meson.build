# Sources of this area; each file is one idea.
poscom_stereo_sources = files(
  'calibration_io.cpp',
  'calibration_report.cpp',
  'camera_fit.cpp',
  'collect.cpp',
  'correspondences.cpp',
  'dlt_calibration.cpp',
  'dlt_model.cpp',
  'file_storage_fields.cpp',
  'locator.cpp',
  'pinhole_calibration.cpp',
  'pinhole_model.cpp',
  'pose_fit.cpp',
  'relative_poses.cpp',
  'rig_placement.cpp',
  'stereo_match.cpp',
  'stereo_model.cpp',
  'table51.cpp',
  'world_map.cpp',
)
# render + detect: only the table 5.1 simulation uses them.
poscom_stereo_deps = [poscom_core_dep, poscom_render_dep, poscom_detect_dep]
if poscom_stereo_sources.length() > 0
  poscom_stereo_dep = declare_dependency(
    link_with : static_library('poscom_stereo', poscom_stereo_sources,
      include_directories : poscom_inc, dependencies : poscom_stereo_deps, pic : true),
    include_directories : poscom_inc, dependencies : poscom_stereo_deps)
else
  poscom_stereo_dep = declare_dependency(dependencies : poscom_stereo_deps)
endif
