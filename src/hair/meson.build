# Hair modelling: straight (relaxed) hair, thesis ch. 3.2 and 4.2.2-4.2.6 (scalp
# selection, control curves, styling, duplicates, interpolation, polylines), and
# natural curly hair as textured layers, ch. 3.1 and 4.2.1 (layers, curly maps).
coil_sources += files(
  'control.c',
  'curly_map.c',
  'curves.c',
  'duplicate.c',
  'head_embree.c',
  'head_sdf.c',
  'interpolate.c',
  'layers.c',
  'parallel.c',
  'polyline.c',
  'scalp.c',
  'strands.c',
  'stray.c',
  'style.c',
)
