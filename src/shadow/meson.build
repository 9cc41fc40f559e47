coil_sources += files('make.c', 'shadow.c', 'shadow_file.c')
