coil_sources += files('builtin.c')
