# Sources of this area (each file one idea) and the areas it uses;
# lib/meson.build makes the library.
poscom_detect_sources = files(
  'auto_response.cpp',
  'camera_response.cpp',
  'change_watch.cpp',
  'coarse_search.cpp',
  'crop_lens.cpp',
  'detector.cpp',
  'edge_fit.cpp',
  'fine_search.cpp',
  'guided_search.cpp',
  'homography.cpp',
  'identification.cpp',
  'line_fit.cpp',
  'noise_estimate.cpp',
  'order_statistic.cpp',
  'photometric_check.cpp',
  'radial_term.cpp',
  'response_estimate.cpp',
  'response_file.cpp',
  'target_graph.cpp',
  'target_mark.cpp',
  'tracker.cpp',
  'tracker_regions.cpp',
  'verification.cpp',
)
poscom_detect_deps = [poscom_core_dep]
