# Sources of this area; each file is one idea.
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
if poscom_train_sources.length() > 0
  poscom_train_dep = declare_dependency(
    link_with : static_library('poscom_train', poscom_train_sources,
      include_directories : poscom_inc, dependencies : poscom_train_deps, pic : true),
    include_directories : poscom_inc, dependencies : poscom_train_deps)
else
  poscom_train_dep = declare_dependency(dependencies : poscom_train_deps)
endif
