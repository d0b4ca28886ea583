# Unit tests (cmocka), one per module, and integration tests that run the
# real fracrig binary on real files.  Every test runs with the source tree
# as its working directory, so etc/ paths resolve as in the README.
srcdir = meson.project_source_root()
test_env = environment()
test_env.set('FRACRIG_SRCDIR', srcdir)
test_env.set('FRACRIG', fracrig.full_path())
test_env.set('FRACSIM', fracsim.full_path())
test_env.set('FRACRIGD', fracrigd.full_path())
test_env.set('ASAN_OPTIONS', 'abort_on_error=1:detect_leaks=1')
test_env.set('UBSAN_OPTIONS', 'halt_on_error=1:print_stacktrace=1')
# The slow tests' case counts (tests/common/tc_cases.h): quick in a
# sanitizer build unless -Dtest_cases says otherwise.
test_cases = get_option('test_cases')
test_quick = test_cases == 'quick' or (test_cases == 'auto' and get_option('b_sanitize') != 'none')
test_env.set('FRACRIG_TEST_QUICK', test_quick ? '1' : '0')
# The order in which `meson test` starts the tests (higher first; the rest
# keep their order, priority 0): the longest first, so that at the end of
# the run no core idles behind one long test.  The integration tests that
# mostly wait (on timeouts, on a daemon's scaled clock, on loopback peers:
# upload, modbus and daemon take a minute of wall time for seconds of CPU)
# start early too, so their waits overlap the others' computing (.ci/run
# gives meson test more jobs than cores for that).
test_priority = {
  'integration/upload' : 95, 'integration/modbus' : 94, 'integration/daemon' : 93,
  'stress/stress' : 90, 'sim/tier' : 85, 'sim/tier_cfddem' : 84,
  'integration/calibrate' : 80, 'integration/fracsim_cfddem' : 83, 'integration/fracsim' : 79, 'sim/physonly' : 70,
  'sim/dem' : 69, 'sim/tier_dem' : 68, 'integration/mpi' : 60, 'integration/html' : 59,
  'sim/cfd_frac' : 50, 'sim/fines' : 49, 'sim/cfd_pack' : 48,
}
subdir('common')

unit_tests = {
  'sim/units'      : [fracsim_dep],
  'sim/conf'       : [fracsim_dep],
  'sim/fluid'      : [fracsim_dep],
  'sim/scene'      : [fracsim_dep],
  'sim/scene_sched': [fracsim_dep],
  'sim/cell'       : [fracsim_dep],
  'sim/analytic'   : [fracsim_dep],
  'sim/verify'     : [fracsim_dep],
  'sim/plan'       : [fracsim_dep],
  'sim/tier'       : [fracsim_dep],
  'sim/accuracy'   : [fracsim_dep],
  'sim/rng'        : [fracsim_dep],
  'sim/util'       : [simbase_dep],
  'sim/regmap'     : [fracsim_dep],
  'sim/faults'     : [fracsim_dep],
  'sim/dem'        : [dem_dep, fracsim_dep],
  'sim/dem_pack'   : [dem_dep],
  'sim/dem_report' : [dem_dep, fracsim_dep],
  'sim/tier_dem'   : [fracsim_dep],
  'sim/calib'      : [fracsim_dep],
  'sim/vtable'     : [fracsim_dep],
  'sim/tier_cfddem': [fracsim_dep],
  'sim/tier_grains': [fracsim_dep],
  'sim/cfd_frac'   : [cfd_dep],
  'sim/cfd_solve'  : [cfd_dep],
  'sim/cfd_pack'   : [cfd_dep],
  'sim/fines'      : [cfd_dep],
  'sim/erosion'    : [fracsim_dep, cfd_dep],
  'sim/cfd_brinkman' : [cfd_dep],
  'sim/cfd_plan'   : [cfd_dep],
  'sim/cfd_mixture': [cfd_dep],
  'drivers/drv_sim': [drivers_dep],
  'drivers/drv_conf': [drivers_dep],
  'drivers/drv_modbus': [drivers_dep, dependency('threads')],
  'drivers/drv_import': [drivers_dep],
  'drivers/drv_replay': [drivers_dep, store_dep],
  'schema/store'   : [store_dep],
  'daemon/recipe'  : [fracd_dep],
  'daemon/rigconf' : [fracd_dep],
  'daemon/rigconf_backend' : [fracd_dep],
  'daemon/reduce'  : [fracd_dep],
  'daemon/report'  : [fracd_dep],
  'daemon/svg'     : [fracd_dep],
  'daemon/safety'  : [fracd_dep],
  'daemon/seq'     : [fracd_dep],
  'daemon/clock'   : [fracd_dep],
  'daemon/control' : [fracd_dep],
  'daemon/cmd'     : [fracd_dep],
  'daemon/replay'  : [fracd_dep],
}
# The sender's unit test needs libcurl (-Dcurl); without it the refusals
# are checked by integration/noupload instead.
if curl_dep.found()
  unit_tests += { 'daemon/upload' : [fracd_dep] }
endif
foreach name, deps : unit_tests
  parts = name.split('/')
  exe = executable('test_' + parts[1], parts[0] / 'test_' + parts[1] + '.c',
    include_directories : config_inc,
    dependencies : deps + [cmocka_dep, tc_dep])
  test(name, exe, env : test_env, workdir : srcdir, suite : 'unit', timeout : 120,
    priority : test_priority.get(name, 0))
endforeach

# The rig's unit test hands the rig a fake tier (tier.h), so its checks of
# the instruments see no physics; its last cases run the registered tiers.
test_rig = executable('test_rig', 'sim/test_rig.c',
  include_directories : config_inc,
  dependencies : [fracsim_dep, cmocka_dep, tc_dep])
test('sim/rig', test_rig, env : test_env, workdir : srcdir, suite : 'unit')

# The physics library alone: built from simphys_dep with no Modbus part,
# and --no-as-needed so that libmodbus among the physics library's
# dependencies, used or not, is loaded and caught (test_physonly.c).
test_physonly = executable('test_physonly', 'sim/test_physonly.c',
  include_directories : config_inc,
  dependencies : [simphys_dep, cmocka_dep],
  link_args : ['-Wl,--no-as-needed'])
# The planner's rules on the grain tiers: some 17 CPU-s on the normal build
# (the whole-cell DEM of the RVE rule 7 of them), so a longer timeout for
# the sanitized build.
test_plan_grains = executable('test_plan_grains', 'sim/test_plan_grains.c',
  include_directories : config_inc,
  dependencies : [fracsim_dep, cmocka_dep, tc_dep])
# One meson test per case (its name the argument), so the cases spread over
# the cores and start early: as one binary it was the ASan run's long pole
# (369 s of the step's 575 s in a clean-clone CI).
foreach c : ['rve', 'freeze', 'resolve', 'idle', 'steady', 'darcy', 'plastic',
             'print', 'no_skip_names']
  test('sim/plan_grains/' + c, test_plan_grains, suite : 'unit', workdir : srcdir,
    env : test_env, args : ['test_' + c],
    timeout : 300, priority : c == 'rve' ? 89 : 87)
endforeach
test('sim/physonly', test_physonly, env : test_env, workdir : srcdir, suite : 'unit',
  timeout : 120, priority : test_priority['sim/physonly'])

# The case map (sim/base/par.h), alone: one process here; integration/mpi
# runs the same binary under mpirun, where its cases spread over the ranks.
test_par = executable('test_par', 'sim/test_par.c',
  include_directories : config_inc,
  dependencies : [simpar_dep, cmocka_dep])
test('sim/par', test_par, env : test_env, workdir : srcdir, suite : 'unit')
test_env.set('TEST_PAR', test_par.full_path())
# '1' when fracsim spreads over MPI ranks (-Dmpi found it); integration/mpi
# skips without it, and so where no mpirun is on PATH.
test_env.set('FRACRIG_MPI', mpi_dep.found() ? '1' : '0')

# The daemon's socket commands (fracrigd_cmd.c) are the daemon program's,
# not the library's: the test builds them with it.
test_fracrigd_cmd = executable('test_fracrigd_cmd', 'daemon/test_fracrigd_cmd.c',
  '../daemon/fracrigd_cmd.c', '../daemon/deliver.c',
  include_directories : config_inc,
  dependencies : [fracd_dep, cmocka_dep, tc_dep])
test('daemon/fracrigd_cmd', test_fracrigd_cmd, env : test_env, workdir : srcdir, suite : 'unit')

# The interop tests' window on driver.h: one frame from any backend.
mbframe = executable('mbframe', 'drivers/mbframe.c', dependencies : [drivers_dep])
test_env.set('MBFRAME', mbframe.full_path())

# The tests' Python, chosen the same way by .ci/install-deps --check, so
# the modules checked there are the ones the tests import (meson_options.txt).
python_path = get_option('python')
if python_path == ''
  python_path = import('fs').exists('/usr/bin/python3') ? '/usr/bin/python3' : 'python3'
endif
python = find_program(python_path)
# the numerical stress tests, their own suite (needs python for the CLI test)
subdir('stress')
message('integration tests run with ' + python.full_path())
# The browser of integration/html (-Dbrowser): its path, or '' when the
# build has none, and the test skips its browser checks (exit 77).
chromium = find_program('chromium', 'chromium-browser', required : get_option('browser'))
test_env.set('FRACRIG_CHROMIUM', chromium.found() ? chromium.full_path() : '')
# A feature the build lacks leaves its tests unregistered, and the test of
# its absence registered instead: upload with libcurl, noupload without.
# They run beside each other and the unit tests: each works in its own
# temporary folder, on ports the kernel picks, with the pack cache's
# atomic writes (it used to be is_parallel : false, which made every one of
# them wait for all running tests to end and run alone: 5 minutes of the
# ASan run on one core).
integration = ['run', 'bad_input', 'cli_io', 'report_schema', 'html', 'modbus', 'fracsim',
               'daemon', 'replay', 'hostile', 'import', 'deps', 'bench_dem', 'bench_cell', 'usage', 'scene_stored',
               'fracsim_cfddem', 'fracsim_cfddem_lift', 'rig_cfddem', 'calibrate', 'mpi', 'bench_accuracy']
integration += curl_dep.found() ? ['upload'] : ['noupload']
foreach t : integration
  test('integration/' + t, python,
    args : [files('integration/test_' + t + '.py')],
    env : test_env, workdir : srcdir, suite : 'integration', timeout : 600,
    priority : test_priority.get('integration/' + t, 0))
endforeach
test('integration/self_contained', python, args : [files('integration/test_self_contained.py')], env : test_env, workdir : srcdir, suite : 'integration', timeout : 60)
subdir('allocfail')
subdir('bench')
subdir('fuzz')
