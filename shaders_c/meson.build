coil_sources += files(
  'builtin.c',
  'constant.c',
  'matte.c',
  'plastic.c',
  'paintedplastic.c',
  'defaultsurface.c',
  'null.c',
  'hair.c',
  'ambientlight.c',
  'distantlight.c',
  'pointlight.c',
  'spotlight.c',
)
