# The numerical stress tests (sim/physics/stress.h): a suite of their own,
# `meson test -C build --suite stress`.  One thread for the dem tier's
# OpenMP loops: on a shared machine spinning threads cost more than they
# save on a small RVE.
# The suite's case counts per tier, in this one place (test_stress.c
# reads them; a build that must be quicker, e.g. under a sanitizer, can
# set smaller ones here).  cfd-dem: the first cases whose grains are
# cheap (see test_stress.c cfddem_few).
# the quick setting (tc_cases.h: a sanitizer build) runs a quarter, one of each grain tier
stress_cases = test_quick ? 'analytic=150,continuum=75,dem=1,cfd-dem=1' : 'analytic=600,continuum=300,dem=3,cfd-dem=2'
stress_env = environment({
  'FRACRIG_STRESS_CASES' : stress_cases,
  'FRACRIG_SRCDIR' : srcdir,
  'ASAN_OPTIONS' : 'abort_on_error=1:detect_leaks=1',
  'UBSAN_OPTIONS' : 'halt_on_error=1:print_stacktrace=1',
  'OMP_NUM_THREADS' : '1',
  'FRACRIG_TEST_QUICK' : test_quick ? '1' : '0',
})
test_stress = executable('test_stress', 'test_stress.c',
  include_directories : config_inc,
  dependencies : [fracsim_dep, dem_dep, cmocka_dep, tc_dep])
test('stress/stress', test_stress, env : stress_env, workdir : srcdir, suite : 'stress',
  timeout : 300, priority : test_priority['stress/stress'])
# The verb: tally, reruns by seed, --json, bad arguments.
test('stress/cli', python, args : [files('test_stress_cli.py')], env : test_env,
  workdir : srcdir, suite : 'stress', timeout : 120)
