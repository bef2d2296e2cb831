# Tests of the core module: one GoogleTest executable, tetdrill_core_tests (label core).
# Other engineers append their sources (test_oracle_*.cpp) to this list.
tetdrill_add_gtest(tetdrill_core_tests
  SOURCES
    test_tet_mesh.cpp
    test_subdivision.cpp
    test_tree_table.cpp
    test_hierarchy.cpp
    test_tool_path.cpp
    test_tool_path_axis.cpp
    test_toolkit.cpp
    test_spatial_hash.cpp
    test_contact.cpp
    test_oracle_volume.cpp
    test_oracle_visibility.cpp
    test_oracle_parity.cpp
    test_oracle_convergence.cpp
    test_oracle_determinism.cpp
    test_render_cells.cpp
    test_incremental_erosion.cpp
    test_plane_skip.cpp
    test_distance_field.cpp
    test_recording.cpp
    test_protect.cpp
    test_carve.cpp
  LIBS tetdrill_core
  LABELS core
  TIMEOUT 300)

# Smooth cut surfaces (issue 16): own executable, so it builds without the whole core suite.
tetdrill_add_gtest(tetdrill_smooth_surface_tests
  SOURCES test_smooth_surface.cpp test_smooth_surface_selfx.cpp test_smooth_budget.cpp
  LIBS tetdrill_core
  LABELS core
  TIMEOUT 300)

# Erosion on several threads (issue 10): own executable, so the TSan preset can build it alone.
# test_round_trip19: the benchmarks' measure of the cache-line round trip between two threads.
tetdrill_add_gtest(tetdrill_parallel_erosion_tests
  SOURCES test_parallel_erosion.cpp test_erosion_threads.cpp
          test_apply14_worker_plans.cpp test_round_trip19.cpp
  LIBS tetdrill_core
  LABELS core
  TIMEOUT 300)
# The threshold and pool test hooks (erosion.h, erosion_threads.h) are internal to core; the
# round trip is the benchmarks' (bench/round_trip.h).
target_include_directories(tetdrill_parallel_erosion_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src
                                                                   ${PROJECT_SOURCE_DIR}/bench)

# The smooth cut's guard (issue 16: what renderers cache smooth corners by), random strokes, and
# one projection's fast paths against the plain rule (its oracle uses core/src's helpers).
tetdrill_add_gtest(tetdrill_smooth_guard_tests
  SOURCES test_smooth_guard.cpp test_smooth_projection_fast.cpp
          test_smooth14_constraint.cpp
  LIBS tetdrill_core
  LABELS core
  TIMEOUT 300)
target_include_directories(tetdrill_smooth_guard_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

# The Erase and Refine rules' paths, the classification's shortcut, the plane settle, the walk's
# per-children shortcuts (issue 10):
# internal API, so core/src is on the path.
tetdrill_add_gtest(tetdrill_resolve_path_tests
  SOURCES test_resolve_cache.cpp test_classify_shortcut.cpp test_plane_settle.cpp
          test_walk_children.cpp test_erase_faces.cpp test_walk_clearance.cpp
          test_surface_walk_resolve.cpp
          test_session_visibility.cpp test_walk13_shortcuts.cpp test_erase13_rules.cpp
          test_child_refs16.cpp test_huge_pages18.cpp test_erase20_limit_child.cpp
  LIBS tetdrill_core
  LABELS core
  TIMEOUT 300)
target_include_directories(tetdrill_resolve_path_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
