# Each test is one CMocka executable tests/test_NAME.c.
test_env = environment()
test_env.set('COIL_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('COIL_SOURCE_ROOT', meson.project_source_root())
test_env.set('CMOCKA_MESSAGE_OUTPUT', 'stdout')
test_depends = []
if is_variable('coil_exe')
  test_env.set('COIL_BIN', coil_exe.full_path())
  test_depends = [coil_exe]
endif

planned_tests = ['math', 'filter', 'image', 'obj', 'head', 'shaders', 'lexer', 'parser',
  'bad_input', 'dice', 'hider', 'shadow', 'render', 'determinism', 'golden', 'cli', 'hair_shader',
  'hair_scalp', 'hair_control', 'hair_style', 'hair_duplicate', 'hair_interpolate', 'hair_polyline',
  'hair_requests', 'regressions']
foreach name : planned_tests
  src = 'test_' + name + '.c'
  if import('fs').exists(src)
    exe = executable('test_' + name, src,
      include_directories : inc,
      dependencies : [coil_dep, cmocka_dep])
    test(name, exe, env : test_env, timeout : 300, depends : test_depends)
  endif
endforeach
