# Sources of this area; each file is one idea.
poscom_render_sources = files(
  'background.cpp',
  'calibration_file.cpp',
  'corner_grid.cpp',
  'default_cell.cpp',
  'image_polygon_paint.cpp',
  'polygon_clip.cpp',
  'render_view.cpp',
  'sensor.cpp',
  'target_raster.cpp',
  'truth_json.cpp',
)
poscom_render_deps = [poscom_core_dep]
if poscom_render_sources.length() > 0
  poscom_render_dep = declare_dependency(
    link_with : static_library('poscom_render', poscom_render_sources,
      include_directories : poscom_inc, dependencies : poscom_render_deps, pic : true),
    include_directories : poscom_inc, dependencies : poscom_render_deps)
else
  poscom_render_dep = declare_dependency(dependencies : poscom_render_deps)
endif
