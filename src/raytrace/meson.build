coil_sources += files('raytrace.c', 'rt_hider.c', 'rt_shadow.c')
