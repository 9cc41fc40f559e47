coil_sources += files('shadow.c', 'shadow_file.c')
