coil_sources += files('context_new.c', 'render.c', 'raytrace_hider.c')
