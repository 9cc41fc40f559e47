coil_sources += files('render.c', 'raytrace_hider.c')
