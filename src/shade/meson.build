coil_sources += files('params.c', 'instance.c')
