coil_sources += files('hider.c', 'hiders.c', 'blend.c', 'occlusion.c')
