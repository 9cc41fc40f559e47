coil_sources += files(
  'mesh_faces.c',
  'scene.c',
)
