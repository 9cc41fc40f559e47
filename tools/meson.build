# coil-bench's harness (statistics, checks, report, charts, scene edits and
# image differences): a library of its own that tests link.
bench_core = static_library('coil_bench_core', 'bench_harness.c', 'bench_report.c', 'bench_chart.c', 'bench_scene.c',
  include_directories : inc,
  dependencies : coil_deps,
  link_with : libcoil.get_static_lib())

coil_bench_exe = executable('coil-bench', 'bench_main.c', 'bench_run.c',
  'bench_fig_curly.c', 'bench_fig_straight.c', 'bench_fig_braids.c', 'bench_fig_render.c',
  'bench_perf.c', 'bench_reference.c', 'bench_blend.c', 'bench_raytrace.c', 'bench_hiders.c',
  include_directories : inc,
  dependencies : coil_deps,
  link_with : [bench_core, libcoil.get_static_lib()])

executable('coil-hairtex', 'hairtex.c',
  include_directories : inc,
  dependencies : coil_deps,
  link_with : libcoil.get_static_lib())
