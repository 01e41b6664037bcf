poscom_core_sources = files(
  'catalog.cpp',
  'cli_args.cpp',
  'image_io.cpp',
  'json_lines.cpp',
  'pinhole.cpp',
  'reference_frame.cpp',
  'target.cpp',
)
poscom_core_dep = declare_dependency(
  link_with : static_library('poscom_core', poscom_core_sources,
    include_directories : poscom_inc, dependencies : poscom_base_deps, pic : true),
  include_directories : poscom_inc, dependencies : poscom_base_deps)
