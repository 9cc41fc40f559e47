project('coil', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 0.63',
  default_options : ['c_std=c11', 'cpp_std=c++17', 'warning_level=3', 'buildtype=release', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments('-D_POSIX_C_SOURCE=200809L', language : 'c')
# coil never reads errno or FP exceptions; these let GCC vectorise the
# shading loops (sqrtf, compare-and-select).
# No fused multiply-adds: the AVX-512 paths (src/hide/sample_wide.c,
# filter_wide.c) must give the portable paths' floats, whatever the compiler's
# default (GCC's GNU modes and clang contract a*b+c where FMA is there).
add_project_arguments('-fno-math-errno', '-fno-trapping-math', '-ffp-contract=off', language : 'c')

m_dep = cc.find_library('m', required : false)
thread_dep = dependency('threads')
png_dep = dependency('libpng')
tiff_dep = dependency('libtiff-4')
# Only the C core of OpenEXR: take the include path from OpenEXR.pc and link
# OpenEXRCore alone, so libcoil needs no C++ runtime.
exr_pc = dependency('OpenEXR')
exr_core_lib = cc.find_library('OpenEXRCore', required : false)
if not exr_core_lib.found()
  exr_core_lib = cc.find_library('OpenEXRCore-' + exr_pc.version().split('.')[0] + '_' + exr_pc.version().split('.')[1])
endif
exr_dep = declare_dependency(dependencies : [exr_pc.partial_dependency(compile_args : true), exr_core_lib])
# Debian ships Embree 3 with a CMake config only.
embree_dep = dependency('embree', method : 'cmake', modules : ['embree'], required : false)
if not embree_dep.found()
  embree_dep = cc.find_library('embree3', has_headers : ['embree3/rtcore.h'])
endif
cmocka_dep = dependency('cmocka', required : get_option('tests'))
# OpenSubdiv (SubdivisionMesh) is C++: one shim file (src/geometry/
# subdiv_osd.cpp) behind a C header; Debian ships no pkg-config file for it.
add_languages('cpp', native : false)
cxx = meson.get_compiler('cpp')
osd_dep = cxx.find_library('osdCPU', has_headers : ['opensubdiv/far/topologyDescriptor.h', 'opensubdiv/bfr/surface.h'])

inc = include_directories('include', 'src', 'shaders_c')

coil_sources = []
subdir('src')
subdir('shaders_c')

coil_deps = [m_dep, thread_dep, png_dep, exr_dep, embree_dep, tiff_dep, osd_dep]

libcoil = both_libraries('coil', coil_sources,
  include_directories : inc,
  dependencies : coil_deps,
  gnu_symbol_visibility : 'hidden',
  link_args : ['-Wl,--version-script=' + meson.current_source_dir() / 'src/libcoil.map'],
  link_depends : 'src/libcoil.map',
  install : true)

coil_dep = declare_dependency(link_with : libcoil.get_static_lib(),
  include_directories : inc, dependencies : coil_deps)

install_headers('include/coil/coil.h', 'include/coil/shader.h', 'include/coil/texture.h', 'include/coil/build.h',
  subdir : 'coil')

pkg = import('pkgconfig')
pkg.generate(libcoil.get_shared_lib(),
  name : 'coil',
  description : 'REYES renderer for African hairstyles',
  subdirs : [],
  requires_private : ['libpng'])

coil_exe = executable('coil', 'src/cli/main.c', 'src/cli/curlymap.c', 'src/cli/merge.c', 'src/cli/farm.c',
  include_directories : inc,
  dependencies : coil_deps,
  link_with : libcoil.get_static_lib(),
  install : true)

# tools before tests: the tests link coil-bench's harness and run it
subdir('tools')
if get_option('tests')
  subdir('tests')
endif
if get_option('fuzz')
  subdir('fuzz')
endif
subdir('examples')
