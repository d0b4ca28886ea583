# Benchmarks: built with the tests, run on demand by tests/bench/run.sh,
# never by `meson test`.
bench_ingest = executable('bench_ingest', 'bench_ingest.c',
  dependencies : [store_dep])
bench_modbus = executable('bench_modbus', 'bench_modbus.c',
  dependencies : [drivers_dep])
bench_cfd = executable('bench_cfd', 'bench_cfd.c',
  dependencies : [cfd_dep])
# the DEM step loop alone on the settled pack of `fracsim bench dem` (for
# callgrind's instruction counts per thread; see the file's head)
bench_dem_steps = executable('bench_dem_steps', 'bench_dem_steps.c',
  dependencies : [dem_dep])
# the plastic slabs' dents on unloading at a step fraction (dem_cell.h)
bench_slab_dt = executable('bench_slab_dt', 'bench_slab_dt.c',
  dependencies : [dem_dep])
# the accuracy benchmark's log-log plot from its CSV (fracsim bench accuracy
# --csv): the daemon's own SVG plots compiled into this tool, since the
# simulator that writes the CSV must not link the daemon
accuracy_plot = executable('accuracy_plot', 'accuracy_plot.c',
  meson.project_source_root() / 'daemon/svg.c',
  include_directories : include_directories('../../daemon'),
  dependencies : [simphys_dep])
# the cfd-dem tier on the rig's path, the first seconds of a container's
# fines: the parcel resolution's convergence (tier_cfddem.c PARCEL_PORE)
bench_rig_fines = executable('bench_rig_fines', 'bench_rig_fines.c',
  dependencies : [simphys_dep])
