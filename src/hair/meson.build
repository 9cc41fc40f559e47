# Hair modelling: straight (relaxed) hair, thesis ch. 3.2 and 4.2.2-4.2.6 (scalp
# selection, control curves, styling, duplicates, interpolation, polylines);
# natural curly hair as textured layers, ch. 3.1 and 4.2.1 (layers, curly maps);
# braids, twists and cornrows, ch. 3.3 and 4.2.4-4.2.7 (frames, generalized
# cylinders, wisps, cornrow guides, partings, strand textures).
coil_sources += files(
  'control.c',
  'cornrow.c',
  'curly_map.c',
  'cylinder.c',
  'curves.c',
  'duplicate.c',
  'frames.c',
  'head_embree.c',
  'head_sdf.c',
  'parting.c',
  'interpolate.c',
  'layers.c',
  'polyline.c',
  'scalp.c',
  'strands.c',
  'stray.c',
  'style.c',
  'wisp.c',
)
