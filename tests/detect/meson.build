# GoogleTest programs of this area, one per file. test_false_targets reads
# photographs with the tools' image reader.
foreach t : ['test_detector', 'test_accuracy', 'test_recognition', 'test_false_targets', 'test_bad_input', 'test_cli', 'test_robustness', 'test_stages',
           'test_homography', 'test_auto_response', 'test_exposure', 'test_tracker', 'test_recall',
           'test_target_mark']
  test(t, executable(t, t + '.cpp', dependencies : [poscom_detect_dep, poscom_render_dep, poscom_tools_dep, gtest_dep], include_directories : test_common_inc),
    env : test_env, suite : 'detect', timeout : 600)
endforeach

# Recall and accuracy per class of light and lens (a benchmark: figures, not
# assertions; test_recall asserts).
benchmark('bench_recall', executable('bench_recall', 'bench_recall.cpp',
    dependencies : [poscom_detect_dep, poscom_render_dep, opencv_dep], include_directories : test_common_inc),
  env : test_env, suite : 'detect', timeout : 1800)
# The Cramer-Rao bound of the vertices beside the measured RMS (a benchmark).
benchmark('bench_crb', executable('bench_crb', 'bench_crb.cpp',
    dependencies : [poscom_detect_dep, poscom_render_dep, opencv_dep], include_directories : test_common_inc),
  env : test_env, suite : 'detect', timeout : 1800)
