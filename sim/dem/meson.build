# The discrete-element core: its own static library, knowing nothing of the
# daemon, SQLite or Modbus.  OpenMP threads the force and integration loops.
omp_dep = dependency('openmp')
# A checksum of the sources that move the grains: it keys the closed packs
# of the cache (dem_cache.h), so a change to the code cannot load a stale one.
dem_src_hash = custom_target('dem_src_hash',
  input : files('dem.c', 'dem_force.c', 'dem_nlist.c', 'dem_pack.c', 'dem_cell.c',
                'dem_cache.c', 'dem.h', 'dem_impl.h', 'dem_pack.h', 'dem_cell.h',
                'dem_cache.h'),
  output : 'dem_src_hash.h',
  command : [find_program('sh'), files('src_hash.sh'), '@OUTPUT@', '@INPUT@'])
libdem = static_library('dem',
  'dem.c', 'dem_force.c', 'dem_nlist.c', 'dem_pack.c', 'dem_bench.c',
  'dem_cache.c', 'dem_cell.c', dem_src_hash,
  # a state to replay a stage from (dem_cell's adaptive step)
  'dem_state.c',
  # what a stage reports, and its VTK snapshots
  'dem_report.c', 'dem_vtk.c',
  include_directories : simbase_inc,
  # simbase: the snapshots' write-then-rename (fileio.h)
  dependencies : [simbase_dep, m_dep, omp_dep],
  # sqrt without the errno branch, and selects instead of jumps in the
  # contact loop (no FP traps are used); the results are the same IEEE values
  c_args : ['-fno-math-errno', '-fno-trapping-math'],
  override_options : ['optimization=3'])
dem_dep = declare_dependency(
  link_with : libdem,
  include_directories : [include_directories('.'), simbase_inc],
  dependencies : [simbase_dep, m_dep, omp_dep])
