# Google Benchmark programs; the numbers in the README come from these. They never fail on timing.

# bench_erosion: a plain program printing JSON (issue 3, Performance). It shares the slow,
# obviously-correct geometry of the core oracles (tests/core/oracle_geometry.h, header-only).
add_executable(bench_erosion bench_erosion.cpp bench_bones.cpp)
target_include_directories(bench_erosion PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_link_libraries(bench_erosion PRIVATE tetdrill_core tetdrill_build_options)
if(TARGET tetdrill_io)  # --mesh-file (real bones, issue 10)
  target_compile_definitions(bench_erosion PRIVATE TETDRILL_BENCH_HAS_IO)
  target_link_libraries(bench_erosion PRIVATE tetdrill_io)
endif()

# bench_pingpong: the round trip of a cache line between two threads (the dev VM's two modes,
# which decide whether a second erosion thread pays; issue 10). JSON.
add_executable(bench_pingpong bench_pingpong.cpp)
target_link_libraries(bench_pingpong PRIVATE Threads::Threads tetdrill_build_options)

# bench_budget: erosion steps under an energy budget (material resistance), a device-like plunge,
# microseconds per step. Prints JSON.
add_executable(bench_budget bench_budget.cpp)
target_link_libraries(bench_budget PRIVATE tetdrill_core tetdrill_build_options)
if(TARGET tetdrill_io)  # MESH.vtu
  target_compile_definitions(bench_budget PRIVATE TETDRILL_BENCH_HAS_IO)
  target_link_libraries(bench_budget PRIVATE tetdrill_io)
endif()

# bench_haptics: the three-thread simulator in real time (issue 5, Performance): haptic loop
# timing at 1 kHz and 4 kHz with erosion and a consumer running. Prints JSON.
if(TARGET tetdrill_haptics)
  add_executable(bench_haptics bench_haptics.cpp)
  target_link_libraries(bench_haptics PRIVATE tetdrill_haptics tetdrill_core tetdrill_build_options)
endif()

# bench_mesh: Philips skull-base DICOM -> VTU, seconds per stage and peak memory (issue 4). JSON.
if(TARGET tetdrill_io)
  add_executable(bench_mesh bench_mesh.cpp bench_mesh_carve.cpp)
  target_compile_definitions(bench_mesh PRIVATE TETDRILL_SHARED_DATA="${TETDRILL_SHARED_DATA_DIR}")
  target_link_libraries(bench_mesh PRIVATE tetdrill_io nlohmann_json::nlohmann_json tetdrill_build_options)
endif()

# tetdrill-render-bench: surface update time per erosion step, without rendering (issue 6). JSON.
if(TARGET tetdrill_render)
  # --device (issue 10 part 4): a device session's render-cell update, through the haptics
  # Simulator's step surfaces.
  add_executable(tetdrill-render-bench bench_surface_update.cpp bench_surface_device.cpp)
  target_link_libraries(tetdrill-render-bench PRIVATE tetdrill_render tetdrill_haptics
                        tetdrill_build_options)
endif()

# bench_smooth_projection: nanoseconds per smooth projection of the corners the render bench's
# stroke projects (issue 16; SmoothProjector::move). JSON.
if(TARGET tetdrill_render)
  add_executable(bench_smooth_projection bench_smooth_projection.cpp)
  target_link_libraries(bench_smooth_projection PRIVATE tetdrill_render tetdrill_build_options)
endif()
