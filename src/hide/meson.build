coil_sources += files('hider.c', 'sample_wide.c', 'resolve.c', 'sample_filter.c', 'hiders.c', 'blend.c', 'occlusion.c')
