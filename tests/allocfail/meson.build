# Allocation-failure injection (test_allocfail.c).  The link wraps the
# allocator calls of every static library linked in (the project's code);
# SQLite and jansson are hooked through their own allocator settings.  Run
# in the plain build (clean returns, no crash) and the ASan build (no leak).
wrap = []
foreach f : ['malloc', 'calloc', 'realloc', 'strdup', 'strndup']
  wrap += '-Wl,--wrap=' + f
endforeach
test_allocfail = executable('test_allocfail', 'test_allocfail.c',
  include_directories : [config_inc, include_directories('../common')],
  dependencies : [fracd_dep, sqlite_dep, jansson_dep],
  link_args : wrap)
# The longest test (2 minutes of CPU in the plain build): two interleaved
# shares of its runs (the argument k/n), started first (priority),
# so that they run side by side and beside the others instead of one core
# working through it alone at the end of the run (854 s of a 854 s test
# step under a load of 25, the rest done long before).
foreach k : ['0', '1']
  test('allocfail/' + k, test_allocfail, args : [k + '/2'], env : test_env, workdir : srcdir,
    suite : 'allocfail', timeout : 1200, priority : 100)
endforeach
