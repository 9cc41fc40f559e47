coil_sources += files('hider.c', 'resolve.c', 'sample_filter.c', 'hiders.c', 'blend.c', 'occlusion.c')
