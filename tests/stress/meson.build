# The numerical stress tests (sim/physics/stress.h): a suite of their own,
# `meson test -C build --suite stress`.  One thread for the dem tier's
# OpenMP loops: on a shared machine spinning threads cost more than they
# save on a small RVE.
stress_env = environment({
  'FRACRIG_SRCDIR' : srcdir,
  'ASAN_OPTIONS' : 'abort_on_error=1:detect_leaks=1',
  'UBSAN_OPTIONS' : 'halt_on_error=1:print_stacktrace=1',
  'OMP_NUM_THREADS' : '1',
  'FRACRIG_TEST_QUICK' : test_quick ? '1' : '0',
})
test_stress = executable('test_stress', 'test_stress.c',
  include_directories : config_inc,
  dependencies : [fracsim_dep, cmocka_dep, tc_dep])
test('stress/stress', test_stress, env : stress_env, workdir : srcdir, suite : 'stress',
  timeout : 300, priority : test_priority['stress/stress'])
# The verb: tally, reruns by seed, --json, bad arguments.
test('stress/cli', python, args : [files('test_stress_cli.py')], env : test_env,
  workdir : srcdir, suite : 'stress', timeout : 120)
