# One program per file; a tool is built when its source exists, so areas can land independently.
tool_names = [
  'poscom-render', 'poscom-detect', 'poscom-bench', 'poscom-demo',
  'poscom-calibrate', 'poscom-locate', 'poscom-collect', 'poscom-table51',
  'poscom-target', 'poscom-train', 'poscom-choose',
  'poscom-handeye',
]
# poscom-table51 carries the thesis's table 5.1 in its binary.
table51_conf = configuration_data()
table51_conf.set('TABLE_5_1_CSV',
  fs.read(meson.project_source_root() / 'tests/data/thesis/table_5_1_positions.csv'))
configure_file(input : 'table51_data.h.in', output : 'table51_data.h',
  configuration : table51_conf)
tool_extra_deps = {'poscom-bench' : [apriltag_dep]}
foreach t : tool_names
  if fs.exists(t + '.cpp')
    executable(t, t + '.cpp',
      dependencies : [poscom_dep] + tool_extra_deps.get(t, []),
      cpp_args : apriltag_dep.found() ? ['-DPOSCOM_HAVE_APRILTAG=1'] : [],
      install : true)
  endif
endforeach
