# The fluid on a grid over a frozen pack: its own static library, knowing
# nothing of the DEM, the daemon, SQLite or Modbus.  It takes the pack as
# flat arrays (cfd.h) and shares only base/err.h: the error codes and the
# message writer fr_fail.
libcfd = static_library('cfd',
  'cfd.c', 'cfd_solve.c', 'cfd_brink.c', 'cfd_plan.c', 'cfd_mg.c', 'cfd_frac.c', 'cfd_drag.c',
  'fines.c',
  'fines_search.c',
  'erosion.c',
  dependencies : [simbase_dep, m_dep])
cfd_dep = declare_dependency(
  link_with : libcfd,
  include_directories : [include_directories('.'), simbase_inc],
  dependencies : [simbase_dep, m_dep])
