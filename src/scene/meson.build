coil_sources += files(
  'scene.c',
)
