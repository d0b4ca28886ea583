libfracd = static_library('fracd',
  'log.c', 'clock.c', 'recipe.c', 'rigconf.c', 'safety.c', 'seq.c',
  'reduce.c', 'report.c', 'report_csv.c', 'report_json.c', 'report_html.c',
  'report_samples.c', 'report_sim.c', 'svg.c', 'upload.c', 'run.c', 'control.c', 'cmd.c',
  'replay.c', 'replay_cli.c',
  include_directories : config_inc,
  dependencies : [drivers_dep, store_dep, jansson_dep, curl_dep])
fracd_dep = declare_dependency(
  link_with : libfracd,
  include_directories : include_directories('.'),
  dependencies : [drivers_dep, store_dep, jansson_dep, curl_dep])
fracrig = executable('fracrig', 'main.c', 'client.c',
  include_directories : config_inc,
  dependencies : [fracd_dep],
  install : true)
# fracrigd: the daemon.  sd_notify readiness with libsystemd (-Dsystemd).
systemd_dep = dependency('libsystemd', required : get_option('systemd'))
fracrigd = executable('fracrigd', 'fracrigd.c', 'fracrigd_cmd.c', 'deliver.c',
  c_args : systemd_dep.found() ? ['-DHAVE_SYSTEMD'] : [],
  include_directories : config_inc,
  dependencies : [fracd_dep, systemd_dep],
  install : true)
