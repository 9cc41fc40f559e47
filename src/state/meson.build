coil_sources += files(
  'state.c',
  'build.c',
  'curly_maps.c',
  'hair_layers.c',
)
