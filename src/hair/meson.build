# Straight (relaxed) hair modelling, thesis ch. 3.2 and 4.2.2-4.2.6: scalp
# selection, control curves, styling, duplicates, interpolation, polylines.
coil_sources += files(
  'control.c',
  'curves.c',
  'duplicate.c',
  'head_embree.c',
  'head_sdf.c',
  'interpolate.c',
  'polyline.c',
  'scalp.c',
  'strands.c',
  'stray.c',
  'style.c',
)
