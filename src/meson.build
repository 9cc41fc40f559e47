# One list per pipeline stage; each stage's folder owns its meson.build.
coil_sources += files(
  'core/context.c',
  'core/error.c',
  'util/array.c',
  'util/dynlib.c',
  'util/embree.c',
  'util/mem.c',
  'util/name_map.c',
  'util/parallel.c',
  'util/vecmath.c',
)
foreach stage : ['scene', 'state', 'rib', 'geometry', 'hair', 'reyes', 'texture', 'shade', 'shadow', 'hide', 'raytrace', 'filter', 'image', 'render']
  subdir(stage)
endforeach
