# Fuzz targets for every file parser and for the detector. With -Dfuzzing=true
# (clang) they are libFuzzer programs; otherwise each replays its corpus as a
# test, so every input that once crashed stays a regression test.
fuzz_targets = {
  'fuzz_catalog' : [poscom_core_dep],
  'fuzz_world_map' : [poscom_stereo_dep],
  'fuzz_correspondences' : [poscom_stereo_dep],
  'fuzz_calibration' : [poscom_stereo_dep],
  'fuzz_detection_lines' : [poscom_stereo_dep],
  'fuzz_detector' : [poscom_detect_dep],
  'fuzz_pose_lines' : [poscom_cell_dep],
}
foreach name, deps : fuzz_targets
  corpus = meson.current_source_dir() / 'corpus' / name.substring(5)
  if get_option('fuzzing')
    exe = executable(name, name + '.cpp', dependencies : deps,
      link_args : ['-fsanitize=fuzzer'])
    # A short, seeded run per target; new inputs go to the build dir, the
    # corpus in the repo is only read. Long runs: tests/fuzz/run-long.sh.
    # libFuzzer exits 77 on a crash by default, which meson counts as a
    # skip: -error_exitcode makes it a failure. Reproducers land in
    # <name>-artifacts/ of the build dir.
    work = meson.current_build_dir() / name + '-corpus'
    artifacts = meson.current_build_dir() / name + '-artifacts'
    run_command('mkdir', '-p', work, artifacts, check : true)
    # The detector's coverage map is large: libFuzzer's entropic schedule
    # spent 62 % of its run updating feature frequencies (see run-long.sh).
    extra = name == 'fuzz_detector' ? ['-entropic=0'] : []
    test(name + '-run', exe,
      args : ['-seed=1', '-runs=' + get_option('fuzz_runs').to_string(),
              '-max_len=20000', '-timeout=10', '-error_exitcode=1',
              '-artifact_prefix=' + artifacts + '/'] + extra + [work, corpus],
      env : test_env, suite : 'fuzz', timeout : 900)
  else
    exe = executable(name, [name + '.cpp', 'replay_main.cpp'], dependencies : deps)
    test(name, exe, args : [corpus], env : test_env, suite : 'fuzz', timeout : 300)
  endif
endforeach
