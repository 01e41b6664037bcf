project('poscom', 'cpp',
  version : '0.1.0',
  license : 'LGPL-2.1-or-later',
  meson_version : '>= 1.0',
  default_options : ['cpp_std=c++17', 'warning_level=2', 'buildtype=release',
                     'b_ndebug=if-release'])

fs = import('fs')
cxx = meson.get_compiler('cpp')

# Fuzzing build (clang): coverage instrumentation everywhere, so libFuzzer
# sees into the library, not just the fuzz entry points. 'edges' counts
# edges only; 'full' also traces every comparison, which guides a long
# campaign past magic values but makes every test of the build 4x slower
# (test_calibration under ASan+UBSan: 171 s against 42 s; release 2.6 s).
if get_option('fuzzing')
  if get_option('fuzz_coverage') == 'full'
    add_project_arguments('-fsanitize=fuzzer-no-link', language : 'cpp')
  else
    add_project_arguments('-fsanitize-coverage=inline-8bit-counters,pc-table',
                          language : 'cpp')
  endif
endif

# UBSan's object-size check stops inlining (Eigen's accessors stay calls:
# 1770 out-of-line functions in one file against 99): test_calibration
# took 87 s with it, 49 s without. AddressSanitizer finds the same overruns.
if get_option('b_sanitize').contains('undefined')
  add_project_arguments('-fno-sanitize=object-size', language : 'cpp')
endif

opencv_dep = dependency('opencv4')
eigen_dep = dependency('eigen3')
json_dep = dependency('nlohmann_json')
thread_dep = dependency('threads')
gtest_dep = dependency('gtest', main : true, required : get_option('tests'))
gst_req = get_option('gst')
gst_dep = dependency('gstreamer-1.0', version : '>= 1.22', required : gst_req)
gstbase_dep = dependency('gstreamer-base-1.0', version : '>= 1.22', required : gst_req)
gstvideo_dep = dependency('gstreamer-video-1.0', version : '>= 1.22', required : gst_req)
gstcheck_dep = dependency('gstreamer-check-1.0', version : '>= 1.22', required : false)
apriltag_dep = dependency('apriltag', required : false)

# Real photographs for backgrounds and false-target tests (a Debian package).
photo_dir = get_option('photo_dir')

subdir('lib')
subdir('tools')
if gst_dep.found() and gstbase_dep.found() and gstvideo_dep.found()
  subdir('gst')
  subdir('plugins')
endif
if get_option('tests')
  subdir('tests')
endif
subdir('pipelines')
