# libposcom: plain C++ on OpenCV and Eigen. No GStreamer here, ever.
# One static library per area, so that an area builds and tests on its own;
# poscom_dep gathers them all for tools, plugins and applications.
poscom_inc = include_directories('.')
poscom_base_deps = [opencv_dep, eigen_dep, json_dep, thread_dep]

# Each area's meson.build sets poscom_<area>_sources and poscom_<area>_deps
# (the areas it uses, which come before it); this loop makes
# poscom_<area>_dep.
poscom_area_deps = []
foreach area : ['core', 'render', 'detect', 'stereo', 'train', 'cell']
  subdir('poscom' / area)
  deps = poscom_base_deps + get_variable('poscom_' + area + '_deps')
  dep = declare_dependency(
    link_with : static_library('poscom_' + area,
      get_variable('poscom_' + area + '_sources'),
      include_directories : poscom_inc, dependencies : deps, pic : true),
    include_directories : poscom_inc, dependencies : deps)
  set_variable('poscom_' + area + '_dep', dep)
  poscom_area_deps += dep
endforeach

poscom_dep = declare_dependency(dependencies : poscom_area_deps)
