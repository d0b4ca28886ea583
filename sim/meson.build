subdir('dem')
subdir('cfd')
libfracsim = static_library('fracsim',
  'err.c', 'fileio.c', 'units.c', 'conf.c', 'channel.c', 'fluid.c',
  'scene.c', 'scene_sched.c', 'analytic.c', 'cell.c', 'plan.c', 'rng.c', 'rig.c',
  # the physics tiers (tier.h): the registry, then one file per tier
  'tier.c', 'tier_analytic.c', 'tier_continuum.c', 'tier_dem.c',
  'regmap.c', 'faults.c', 'serve.c',
  dependencies : [inih_dep, m_dep, modbus_dep, dem_dep])
fracsim_dep = declare_dependency(
  link_with : libfracsim,
  include_directories : include_directories('.'),
  dependencies : [inih_dep, m_dep, modbus_dep, dem_dep])
fracsim = executable('fracsim', 'fracsim.c', dependencies: [fracsim_dep, dem_dep], install: true)
