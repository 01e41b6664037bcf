# libposcom: plain C++ on OpenCV and Eigen. No GStreamer here, ever.
# One static library per area, so that an area builds and tests on its own;
# poscom_dep gathers them all for tools, plugins and applications.
poscom_inc = include_directories('.')
poscom_base_deps = [opencv_dep, eigen_dep, json_dep, thread_dep]

# poscom_area(name, sources, deps) -> dependency
subdir('poscom/core')   # poscom_core_dep
subdir('poscom/render') # poscom_render_dep
subdir('poscom/detect') # poscom_detect_dep
subdir('poscom/stereo') # poscom_stereo_dep
subdir('poscom/train')  # poscom_train_dep
subdir('poscom/cell')   # poscom_cell_dep

poscom_dep = declare_dependency(dependencies : [poscom_core_dep,
  poscom_render_dep, poscom_detect_dep, poscom_stereo_dep, poscom_train_dep,
  poscom_cell_dep])
