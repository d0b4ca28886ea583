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
# The longest test (3 minutes under ASan): started first (priority), so
# the others run beside it instead of after it, rather than leaving a core
# idle at the end of the run.
test('allocfail', test_allocfail, env : test_env, workdir : srcdir, suite : 'allocfail',
  timeout : 1200, priority : 100)
