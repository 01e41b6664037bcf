# Sources of this area (each file one idea) and the areas it uses;
# lib/meson.build makes the library.
poscom_render_sources = files(
  'background.cpp',
  'board_raster.cpp',
  'calibration_file.cpp',
  'corner_grid.cpp',
  'cell_rigs.cpp',
  'default_cell.cpp',
  'image_polygon_paint.cpp',
  'polygon_clip.cpp',
  'render_view.cpp',
  'sensor.cpp',
  'target_raster.cpp',
  'truth_json.cpp',
)
poscom_render_deps = [poscom_core_dep]
