# Straight (relaxed) hair modelling, thesis ch. 3.2 and 4.2.2-4.2.6: scalp
# selection, control curves, styling, duplicates, interpolation, polylines.
# Braids, twists and cornrows, thesis ch. 3.3, 4.2.4-4.2.7: frames,
# generalized cylinders, wisps, cornrow guides, partings, strand textures.
coil_sources += files(
  'control.c',
  'cornrow.c',
  'cylinder.c',
  'curves.c',
  'duplicate.c',
  'frames.c',
  'head_embree.c',
  'head_sdf.c',
  'parting.c',
  'interpolate.c',
  'polyline.c',
  'scalp.c',
  'strands.c',
  'stray.c',
  'style.c',
  'wisp.c',
)
