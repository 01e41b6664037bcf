# One program per file; a tool is built when its source exists, so areas can land independently.
tool_names = [
  'poscom-render', 'poscom-detect', 'poscom-bench', 'poscom-demo',
  'poscom-calibrate', 'poscom-locate', 'poscom-collect', 'poscom-table51',
  'poscom-target', 'poscom-train', 'poscom-choose',
]
tool_extra_deps = {'poscom-bench' : [apriltag_dep]}
foreach t : tool_names
  if fs.exists(t + '.cpp')
    executable(t, t + '.cpp',
      dependencies : [poscom_dep] + tool_extra_deps.get(t, []),
      cpp_args : apriltag_dep.found() ? ['-DPOSCOM_HAVE_APRILTAG=1'] : [],
      install : true)
  endif
endforeach
