# What the tests share (tc.h): plain helpers in a library that the unit
# tests and the fuzz targets link; the cmocka fixtures are header only
# (tc_assert.h, tc_store.h, tc_scene.h) and come with the include path.
tc_lib = static_library('tc', 'tc.c')
tc_dep = declare_dependency(link_with : tc_lib,
  include_directories : include_directories('.'))
