# Fuzz targets (README "Fuzzing").  Each target is built in every build as
# a replay of its committed corpus (`meson test --suite fuzz-smoke`), and,
# with -Dfuzz=true under clang, as a libFuzzer binary (tests/fuzz/run.sh
# sets that build up in build-fuzz).
fuzz_targets = {
  'recipe'  : {'deps' : [fracd_dep]},
  'rigconf' : {'deps' : [fracd_dep]},
  'scene'   : {'deps' : [fracsim_dep]},
  'regmap'  : {'deps' : [fracsim_dep]},
  'csv'     : {'deps' : [fracd_dep]},
  'ctl'     : {'deps' : [fracd_dep]},
  'modbus'  : {'deps' : [drivers_dep, modbus_dep, tc_dep], 'link' : ['-Wl,--wrap=modbus_connect']},
  'report'  : {'deps' : [fracd_dep]},
}
fuzz_common = files('fuzz_common.c')
fuzz_replay_main = files('replay_main.c')
fuzz_env = environment()
fuzz_env.set('FRACRIG_SRCDIR', meson.project_source_root())
fuzz_env.set('ASAN_OPTIONS', 'abort_on_error=1:detect_leaks=1')
fuzz_env.set('UBSAN_OPTIONS', 'halt_on_error=1:print_stacktrace=1')

if get_option('fuzz') and cc.get_id() != 'clang'
  error('-Dfuzz=true needs clang (CC=clang): libFuzzer is clang\'s')
endif

foreach name, t : fuzz_targets
  src = files('fuzz_' + name + '.c')
  link = t.get('link', [])
  exe = executable('fuzz_' + name + '_replay', src, fuzz_common, fuzz_replay_main,
    include_directories : config_inc,
    dependencies : t['deps'],
    link_args : link)
  test('fuzz/' + name, exe,
    args : [meson.current_source_dir() / 'corpus' / name],
    env : fuzz_env, workdir : meson.project_source_root(),
    suite : 'fuzz-smoke', timeout : 120)
  if get_option('fuzz')
    executable('fuzz_' + name, src, fuzz_common,
      include_directories : config_inc,
      dependencies : t['deps'],
      c_args : ['-fsanitize=fuzzer'],
      link_args : link + ['-fsanitize=fuzzer'])
  endif
endforeach
