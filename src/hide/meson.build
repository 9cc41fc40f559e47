coil_sources += files('hider.c')
