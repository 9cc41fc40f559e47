coil_sources += files('render.c')
