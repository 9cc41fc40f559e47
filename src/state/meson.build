coil_sources += files(
  'state.c',
  'build.c',
)
