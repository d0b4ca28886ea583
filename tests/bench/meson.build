# Benchmarks: built with the tests, run on demand by tests/bench/run.sh,
# never by `meson test`.
bench_ingest = executable('bench_ingest', 'bench_ingest.c',
  dependencies : [store_dep])
bench_modbus = executable('bench_modbus', 'bench_modbus.c',
  dependencies : [drivers_dep])
bench_cfd = executable('bench_cfd', 'bench_cfd.c',
  dependencies : [cfd_dep])
