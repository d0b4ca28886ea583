# sim/ in three libraries, each knowing only the ones above it:
#   base/    what every layer uses: errors, units, the INI tables, the
#            channel table, the random numbers, whole-file reads;
#   physics/ the scene, the fluid, the tiers, the planner, the virtual rig
#            (base only: it does not link libmodbus);
#   modbus/  the register map and its codec, the faults, `fracsim serve`
#            (physics and libmodbus).
# dem/ and cfd/ are the particle and grid cores, each on the base alone.
subdir('base')
subdir('dem')
subdir('cfd')
subdir('physics')
subdir('modbus')
# The umbrella the rest of the build links: every part of sim/.
fracsim_dep = declare_dependency(dependencies : [simbase_dep, simphys_dep, simmodbus_dep])
fracsim = executable('fracsim', 'fracsim.c', dependencies: [fracsim_dep, dem_dep, simpar_dep], install: true)
