# libposcom: plain C++ on OpenCV and Eigen. No GStreamer here, ever.
poscom_sources = []
poscom_headers = []
subdir('poscom/core')
subdir('poscom/render')
subdir('poscom/detect')
subdir('poscom/stereo')
subdir('poscom/train')

poscom_inc = include_directories('.')
poscom_deps = [opencv_dep, eigen_dep, json_dep, thread_dep]
libposcom = static_library('poscom', poscom_sources,
  include_directories : poscom_inc,
  dependencies : poscom_deps,
  pic : true)
poscom_dep = declare_dependency(link_with : libposcom,
  include_directories : poscom_inc,
  dependencies : poscom_deps)
