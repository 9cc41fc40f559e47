executable('coil-bench', 'bench.c',
  include_directories : inc,
  dependencies : coil_deps,
  link_with : libcoil.get_static_lib())
