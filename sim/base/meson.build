# The base every layer uses; it depends on nothing but libinih and libm.
libsimbase = static_library('simbase',
  'err.c', 'fileio.c', 'units.c', 'conf.c', 'channel.c', 'rng.c',
  dependencies : [inih_dep, m_dep])
simbase_inc = include_directories('.')
simbase_dep = declare_dependency(
  link_with : libsimbase,
  include_directories : simbase_inc,
  dependencies : [inih_dep, m_dep])
