# tetdrill_core: the erosion engine. C++20 standard library only (never VTK/Qt/ITK/TetGen; no Eigen, see ../CMakeLists.txt).
add_library(tetdrill_core STATIC
  src/tet_mesh.cpp
  src/hierarchical_mesh.cpp
  src/hierarchy_state.cpp
  src/root_grid.cpp
  src/capsule_classify.cpp
  src/neighbours.cpp
  src/visibility.cpp
  src/visibility_check.cpp
  src/erosion.cpp
  src/erosion_parallel.cpp
  src/erosion_budget.cpp
  src/erosion_threads.cpp
  src/surface_walk.cpp
  src/smooth_surface_cleanup.cpp
  src/smooth_surface_projection.cpp
  src/smooth_surface_separation.cpp
  src/fragments.cpp
  src/hierarchy_io.cpp
  src/tool_path.cpp
  src/subdivision_scheme.cpp
  src/tree_table.cpp
  src/tool.cpp
  src/spatial_hash.cpp
  src/contact.cpp
  src/csv.cpp
  src/atomic_file.cpp
  src/percentile.cpp
  src/file_names.cpp
  src/distance_field.cpp
  src/carve_field.cpp
  src/carve.cpp
  src/structure_monitor.cpp
  src/recording.cpp
  src/recording_reader.cpp
  src/recording_writer.cpp
  src/protection.cpp
)
add_library(TetDrill::core ALIAS tetdrill_core)
target_include_directories(tetdrill_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tetdrill_core PUBLIC Threads::Threads PRIVATE tetdrill_build_options)
set_target_properties(tetdrill_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
