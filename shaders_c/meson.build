coil_sources += files()
