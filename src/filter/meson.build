coil_sources += files('filter.c')
