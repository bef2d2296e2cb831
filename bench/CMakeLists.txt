# Google Benchmark programs; the numbers in the README come from these. They never fail on timing.

# bench_erosion: a plain program printing JSON (issue 3, Performance). It shares the slow,
# obviously-correct geometry of the core oracles (tests/core/oracle_geometry.h, header-only).
add_executable(bench_erosion bench_erosion.cpp)
target_include_directories(bench_erosion PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
target_link_libraries(bench_erosion PRIVATE tetdrill_core tetdrill_build_options)
