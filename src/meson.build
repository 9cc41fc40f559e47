# One list per pipeline stage; each stage's folder owns its meson.build.
coil_sources += files(
  'core/context.c',
  'util/mem.c',
  'util/vecmath.c',
  'scene/scene.c',
)
foreach stage : ['scene', 'geometry', 'hair', 'reyes', 'texture', 'shade', 'shadow', 'hide', 'filter', 'image', 'render']
  subdir(stage)
endforeach
