project('fracrig', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0',
  default_options : ['c_std=c17', 'warning_level=2', 'buildtype=debugoptimized'])

cc = meson.get_compiler('c')
add_project_arguments(
  '-D_POSIX_C_SOURCE=200809L',
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes',
  '-Wformat=2', '-Wno-format-nonliteral',
  language : 'c')

# Every dependency is found with pkg-config.  libmodbus is the Modbus
# backend's and always required; libcurl (the uploader) and libsystemd
# (daemon/meson.build) are feature options (meson_options.txt).
m_dep       = cc.find_library('m')
sqlite_dep  = dependency('sqlite3', version : '>= 3.37')   # STRICT tables
inih_dep    = dependency('inih')
jansson_dep = dependency('jansson')
modbus_dep  = dependency('libmodbus')
curl_dep    = dependency('libcurl', required : get_option('curl'))
cmocka_dep  = dependency('cmocka', required : get_option('tests'))
# MPI (OpenMPI's libmpi, found by meson's mpi lookup: mpicc --showme or
# pkg-config ompi-c) lets `fracsim sweep` spread its cases over the ranks
# of mpirun or srun (sim/base/par.h).  auto: a machine without it builds
# the serial map.  Its headers are system headers to -Werror.
mpi_dep     = dependency('mpi', language : 'c', required : get_option('mpi')).as_system()

conf = configuration_data()
conf.set_quoted('FRACRIG_VERSION', meson.project_version())
# 0 or 1, tested with #if: without it upload.c and deliver.c build their
# stubs, and a rig config with an [upload] url is refused.
conf.set10('HAVE_CURL', curl_dep.found())
# 0 or 1: without it sim/base/par.c runs every case in the one process.
conf.set10('HAVE_MPI', mpi_dep.found())
configure_file(output : 'config.h', configuration : conf)
config_inc = include_directories('.')

subdir('sim')
subdir('schema')
subdir('drivers')
subdir('daemon')
if get_option('tests')
  subdir('tests')
endif

summary({'libsystemd (sd_notify)' : systemd_dep.found(),
         'libcurl (upload)'       : curl_dep.found(),
         'MPI (sweep over ranks)' : mpi_dep.found()}, section : 'Optional features')
