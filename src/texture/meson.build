coil_sources += files('pyramid.c', 'lookup.c', 'maps.c', 'cache.c', 'texfile.c')
