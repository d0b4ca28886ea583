# The physics: scene, fluid, the tiers, the planner and the virtual rig.
# It builds on the base alone and must not link libmodbus: the register
# map belongs to modbus/; the rig speaks channels (base/channel.h).
# tests/sim/test_physonly.c, built from simphys_dep alone, fails if it does.
# The accuracy table fidelity = auto chooses from (accuracy.h): the bench's
# committed CSV, compiled in as text by a build-time tool, so the program
# carries the table it was built with and names the file.
embed_text = executable('embed_text', 'embed_text.c', native : true)
acc_csv_c = custom_target('accuracy_csv',
  input : meson.project_source_root() / 'tests/bench/results/accuracy.csv',
  output : 'accuracy_csv.c',
  command : [embed_text, '@INPUT@', '@OUTPUT@', 'acc_table_csv',
             'tests/bench/results/accuracy.csv'])
libsimphys = static_library('simphys',
  'fluid.c', 'scene.c', 'scene_sched.c', 'analytic.c', 'cell.c', 'plan.c', 'rig.c',
  # numerical stress tests: seeded scenes at the extremes (stress.h)
  'stress.c',
  # the table fracsim validate prints, a tier beside the continuum (vtable.h)
  'vtable.c',
  # the physics tiers (tier.h): the registry, then one file per tier
  'tier.c', 'tier_analytic.c', 'tier_continuum.c',
  'calib.c',  # fracsim calibrate: the closures' fits and their least squares (calib.h)
  # what the two grain tiers share: the load check, the re-settling rule
  'tier_grains.c',
  # the dem tier: the mechanics from grains (the dem/ core, on the base alone)
  'tier_dem.c',
  # the cfd-dem tier: the dem/ pack with the cfd/ fluid on a grid over it
  'tier_cfddem.c',
  # run time against error (fracsim bench accuracy) and auto's table
  'accuracy.c', 'accuracy_table.c', 'accuracy_goals.c', acc_csv_c,
  dependencies : [simbase_dep, dem_dep, cfd_dep])
simphys_dep = declare_dependency(
  link_with : libsimphys,
  include_directories : include_directories('.'),
  dependencies : [simbase_dep, dem_dep, cfd_dep])
