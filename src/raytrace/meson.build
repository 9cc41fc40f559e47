coil_sources += files('raytrace.c', 'rt_shadow.c')
