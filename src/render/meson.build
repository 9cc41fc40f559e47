coil_sources += files('buckets.c', 'stats.c', 'context_new.c', 'grid_cache.c', 'outputs.c', 'tiles.c', 'render.c', 'piece.c', 'raytrace_hider.c')
