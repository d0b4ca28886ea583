# The Modbus pieces: the register map and its codec, the faults and the
# server of `fracsim serve`.  Only this part of sim/ links libmodbus.
libsimmodbus = static_library('simmodbus',
  'regmap.c', 'faults.c', 'serve.c',
  dependencies : [simphys_dep, modbus_dep])
simmodbus_dep = declare_dependency(
  link_with : libsimmodbus,
  include_directories : include_directories('.'),
  dependencies : [simphys_dep, modbus_dep])
