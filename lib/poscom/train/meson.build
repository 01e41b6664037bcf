# Sources of this area (each file one idea) and the areas it uses;
# lib/meson.build makes the library.
poscom_train_sources = files(
  'ratio_table.cpp',
  'target_set_choice.cpp',
  'printer_response.cpp',
  'print_layout.cpp',
  'print_svg.cpp',
  'print_pdf.cpp',
  'print_raster.cpp',
  'brightness_probe.cpp',
  'seed_locate.cpp',
  'brightness_training.cpp',
  'gray_step_response.cpp',
)
poscom_train_deps = [poscom_core_dep, poscom_detect_dep]
