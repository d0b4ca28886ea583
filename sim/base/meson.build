# The base every layer uses; it depends on nothing but libinih and libm.
# util.c holds the small helpers (a monotonic clock, trim, ...) written once.
libsimbase = static_library('simbase',
  'err.c', 'fileio.c', 'units.c', 'conf.c', 'channel.c', 'rng.c', 'util.c',
  dependencies : [inih_dep, m_dep])
simbase_inc = include_directories('.')
simbase_dep = declare_dependency(
  link_with : libsimbase,
  include_directories : simbase_inc,
  dependencies : [inih_dep, m_dep])
# The case map of par.h on its own, since it alone links MPI (when the build
# has it): only fracsim and the map's test link it.
libsimpar = static_library('simpar', 'par.c',
  include_directories : config_inc,
  dependencies : [simbase_dep, mpi_dep])
simpar_dep = declare_dependency(
  link_with : libsimpar,
  include_directories : simbase_inc,
  dependencies : [simbase_dep, mpi_dep])
