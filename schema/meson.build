# The .sql migrations are compiled into the program, so a fracrig binary
# always carries the schema it expects.
embed = executable('embed', 'embed.c', native : true)
migrations = files('001_init.sql', '002_outbox.sql', '004_wide_frame.sql',
  '005_stage_failed.sql', '006_scene_text.sql')
schema_sql_h = custom_target('schema_sql.h',
  input : migrations,
  output : 'schema_sql.h',
  command : [embed, '@OUTPUT@', '@INPUT@'])
libfracstore = static_library('fracstore', 'store.c', 'store_read.c', 'store_outbox.c', schema_sql_h,
  dependencies : [sqlite_dep, fracsim_dep])
store_dep = declare_dependency(
  link_with : libfracstore,
  include_directories : include_directories('.'),
  dependencies : [sqlite_dep, fracsim_dep])
