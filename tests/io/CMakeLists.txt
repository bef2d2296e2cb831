# Tests of the io module (label io). Phantoms are written by the tests under TETDRILL_TEST_OUTPUT
# (NIfTI and DICOM through ITK, hence ITK here); real data comes from ../shared/data.
find_package(ZLIB REQUIRED)  # the corrupt-input tests write gzip and zlib data
tetdrill_add_gtest(tetdrill_io_tests
  SOURCES
    phantoms.cpp
    test_mesh_files.cpp
    test_ct_pipeline.cpp
    test_real_ct.cpp
    test_corrupt_inputs.cpp
    test_mesh_quality.cpp
    test_mesh_fidelity.cpp
    test_carve.cpp
    structure_phantom.cpp
    test_label_map.cpp
    test_cavity_compare.cpp
    test_fuzz_regressions.cpp
    test_tet_subset.cpp
  LIBS tetdrill_io tetdrill_core ${ITK_LIBRARIES} ZLIB::ZLIB
  LABELS io
  TIMEOUT 600)
target_include_directories(tetdrill_io_tests PRIVATE ${ITK_INCLUDE_DIRS})
# io-internal helpers tested directly (tet_subset.h).
target_include_directories(tetdrill_io_tests PRIVATE ${CMAKE_SOURCE_DIR}/io/src)

# Smooth cut surfaces (issue 16) on the headsq CT mesh: own executable (meshes the CT once).
tetdrill_add_gtest(tetdrill_smooth_headsq_tests
  SOURCES test_smooth_headsq.cpp
  LIBS tetdrill_io tetdrill_core ${ITK_LIBRARIES}
  LABELS io
  TIMEOUT 600)
target_include_directories(tetdrill_smooth_headsq_tests PRIVATE ${ITK_INCLUDE_DIRS})

# Exit codes and "nothing written" of the command line (the CLI exists when IO and HAPTICS are on).
if(TARGET tetdrill)
  add_test(NAME io_cli_ct_commands
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:tetdrill> ${TETDRILL_SHARED_DATA_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/io_cli_out)
  set_tests_properties(io_cli_ct_commands PROPERTIES LABELS io TIMEOUT 300)
  add_test(NAME io_cli_corrupt_inputs
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_corrupt_test.sh $<TARGET_FILE:tetdrill>
            ${TETDRILL_SHARED_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/io_cli_corrupt_out)
  set_tests_properties(io_cli_corrupt_inputs PROPERTIES LABELS io TIMEOUT 120)
  add_test(NAME io_cli_carve
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_carve_test.sh $<TARGET_FILE:tetdrill>
            ${TETDRILL_SHARED_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/io_cli_carve_out)
  set_tests_properties(io_cli_carve PROPERTIES LABELS io TIMEOUT 300)
endif()
