coil_sources += files('buckets.c', 'context_new.c', 'outputs.c', 'tiles.c', 'render.c', 'raytrace_hider.c')
