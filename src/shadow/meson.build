coil_sources += files('shadow.c')
