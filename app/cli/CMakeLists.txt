# `tetdrill`: every step headless (drill, mesh, info, simulate, render).
add_executable(tetdrill
  main.cpp
  cmd_drill.cpp
  cmd_ct.cpp
  cmd_simulate.cpp
  burr_options.cpp
  cmd_render.cpp
  render_cli.cpp
  cmd_compare.cpp
  cli_support.cpp
  structure_cli.cpp
  mesh_carve.cpp
  session_record.cpp
  replay_support.cpp
  cmd_replay.cpp
  cmd_report.cpp
  report_metrics.cpp
  report_html.cpp
)
target_link_libraries(tetdrill PRIVATE tetdrill_core tetdrill_io tetdrill_haptics tetdrill_render
  tetdrill_versions CLI11::CLI11 nlohmann_json::nlohmann_json tetdrill_build_options)
install(TARGETS tetdrill RUNTIME DESTINATION bin)
