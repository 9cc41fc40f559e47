coil_sources += files(
  'lexer.c',
  'parser.c',
  'state.c',
  'load.c',
  'demo.c', 'rig.c',
  'hair_requests.c',
  'braid_requests.c',
)
