# Sources of this area; each file is one idea.
poscom_detect_sources = files(
  'camera_response.cpp',
  'coarse_search.cpp',
  'detector.cpp',
  'fine_search.cpp',
  'guided_search.cpp',
  'homography.cpp',
  'identification.cpp',
  'line_fit.cpp',
  'order_statistic.cpp',
  'target_graph.cpp',
  'verification.cpp',
)
poscom_detect_deps = [poscom_core_dep]
if poscom_detect_sources.length() > 0
  poscom_detect_dep = declare_dependency(
    link_with : static_library('poscom_detect', poscom_detect_sources,
      include_directories : poscom_inc, dependencies : poscom_detect_deps, pic : true),
    include_directories : poscom_inc, dependencies : poscom_detect_deps)
else
  poscom_detect_dep = declare_dependency(dependencies : poscom_detect_deps)
endif
