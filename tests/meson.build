# Each test is one CMocka executable tests/test_NAME.c.
test_env = environment()
test_env.set('COIL_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('COIL_SOURCE_ROOT', meson.project_source_root())
test_env.set('CMOCKA_MESSAGE_OUTPUT', 'stdout')
test_env.set('COIL_BIN', coil_exe.full_path())
test_depends = [coil_exe]

tests = ['math', 'filter', 'image', 'obj', 'head', 'shaders', 'hair_shader', 'lexer', 'parser',
  'bad_input', 'dice', 'hider', 'shadow', 'render', 'golden', 'cli', 'regressions',
  'hair_scalp', 'hair_control', 'hair_style', 'hair_duplicate', 'hair_interpolate', 'hair_polyline', 'hair_parallel',
  'hair_requests', 'texture', 'layer_compositing', 'hair_layers', 'hairlayer_shader', 'hair_layers_requests',
  'coverage', 'raytrace', 'blend', 'hair_braid', 'hair_braid_requests', 'limits']
tests += ['rib_structure']
tests += ['builder']
tests += ['prims']
tests += ['rib_pixels']
tests += ['farm'] # render farms: tiles, merge, frames, turntable (docs/farm.md)
tests += ['subdiv']
tests += ['raytrace_opacity']
tests += ['rib_objects'] # polygons with holes, retained geometry (docs/scene-format.md)
tests += ['reyes_work'] # quads diced whole, hidden grids not shaded (docs/performance.md)
tests += ['shadow_bounds'] # shadow-map bounds: fast lookups equal the full filter (docs/shadows.md)
tests += ['texture_maps'] # fast lookup paths equal the plain ones (docs/textures.md)
tests += ['grid_cache'] # straddling grids shaded once; images independent of buckets (docs/performance.md)
tests += ['dice_mesh'] # mesh faces diced row by row, edge size estimates, raster bounds (docs/performance.md)
tests += ['render_threads'] # images and PNG files the same for any thread count; PNG samples are Quantize (docs/performance.md)
tests += ['filter_gather'] # the pixel filter's fast gather equals a plain one, the 16-lane one the portable one (docs/performance.md)
tests += ['sample_wide'] # the 16-lane sampler stores what the portable one does (docs/performance.md)
tests += ['lexer_floats'] # the loader's number fast path equals the conversion it replaced (docs/performance.md)
tests += ['dynlib'] # Embree and libtiff opened on first use (docs/performance.md, Start-up)
tests += ['curve_dice'] # curve dicing's fast paths equal the plain formulas (docs/performance.md)
tests += ['render_stats'] # --stats' stages add up to no more than the wall clock (docs/performance.md)
foreach name : tests
  exe = executable('test_' + name, 'test_' + name + '.c',
    include_directories : inc,
    dependencies : [coil_dep, cmocka_dep])
  test(name, exe, env : test_env, timeout : 300, depends : test_depends)
endforeach

# coil-bench's harness (tools/meson.build: bench_core), and a smoke run of
# one tiny figure (fig 6.3 at 64x48) that checks the files it writes.
test('bench_harness', executable('test_bench_harness', 'test_bench_harness.c',
    include_directories : [inc, include_directories('../tools')],
    dependencies : [coil_deps, cmocka_dep], link_with : [bench_core, libcoil.get_static_lib()]),
  env : test_env)
test('bench_smoke', coil_bench_exe, args : ['--smoke', '--out', 'bench-smoke'], env : test_env, timeout : 300)
test('bench_unknown_figure', coil_bench_exe, args : ['--figs', '6.99'], env : test_env, should_fail : true)

# Checks that are scripts rather than CMocka programs.
python = find_program('python3')
nm = find_program('nm')
test('exports', python, args : [meson.project_source_root() / 'tools/check_exports.py',
  libcoil.get_shared_lib().full_path(), nm.full_path()], depends : [libcoil.get_shared_lib()])
test('layers', python, args : [meson.project_source_root() / 'tools/check_layers.py', meson.project_source_root()])
test('bantu_knots_guides', python, args : [meson.project_source_root() / 'tools/bantu_knots.py', '--check',
  meson.project_source_root() / 'scenes/showcase/bantu_knots.coil'])
