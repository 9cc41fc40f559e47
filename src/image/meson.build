coil_sources += files('sink.c', 'png.c', 'exr.c', 'srgb.c')
