# GoogleTest programs of this area: one per file, built when the file exists.
foreach t : ['test_choose', 'test_print', 'test_probe', 'test_train', 'test_roundtrip']
  if fs.exists(t + '.cpp')
    test(t, executable(t, t + '.cpp', dependencies : [poscom_train_dep, gtest_dep], include_directories : test_common_inc),
      env : test_env, suite : 'train', timeout : 600)
  endif
endforeach
