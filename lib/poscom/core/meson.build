poscom_sources += files(
  'catalog.cpp',
  'image_io.cpp',
  'json_lines.cpp',
  'target.cpp',
)
