coil_sources += files(
  'state.c',
  'build.c',
  'hair_layers.c',
)
