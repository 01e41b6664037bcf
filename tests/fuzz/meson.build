# Fuzz targets for every file parser and for the detector. With -Dfuzzing=true
# (clang) they are libFuzzer programs; otherwise each replays its corpus as a
# test, so every input that once crashed stays a regression test.
fuzz_targets = {
  'fuzz_catalog' : [poscom_core_dep],
  'fuzz_world_map' : [poscom_stereo_dep],
  'fuzz_correspondences' : [poscom_stereo_dep],
  'fuzz_calibration' : [poscom_stereo_dep],
  'fuzz_detector' : [poscom_detect_dep],
}
foreach name, deps : fuzz_targets
  corpus = meson.current_source_dir() / 'corpus' / name.substring(5)
  if get_option('fuzzing')
    executable(name, name + '.cpp', dependencies : deps,
      cpp_args : ['-fsanitize=fuzzer-no-link'], link_args : ['-fsanitize=fuzzer'])
  else
    exe = executable(name, [name + '.cpp', 'replay_main.cpp'], dependencies : deps)
    test(name, exe, args : [corpus], env : test_env, suite : 'fuzz', timeout : 300)
  endif
endforeach
