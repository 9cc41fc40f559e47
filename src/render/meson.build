coil_sources += files('context_new.c', 'render.c')
