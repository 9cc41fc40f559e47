# The RIB front end: lexer and parser, the request table, and the request
# handlers by family (rib/handlers.h).
coil_sources += files(
  'lexer.c',
  'parser.c',
  'decls.c',
  'source.c',
  'diag.c',
  'names.c',
  'params.c',
  'request.c',
  'requests.c',
  'req_frames.c',
  'req_options.c',
  'req_attributes.c',
  'req_shading.c',
  'req_texture.c',
  'req_geometry.c',
  'req_hair.c',
  'req_hair_style.c',
  'rig.c',
  'load.c',
  'demo.c',
)
