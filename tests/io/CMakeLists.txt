# Tests of the io module (label io). Phantoms are written by the tests under TETDRILL_TEST_OUTPUT;
# real data comes from ../shared/data.
tetdrill_add_gtest(tetdrill_io_tests
  SOURCES
    test_mesh_files.cpp
  LIBS tetdrill_io tetdrill_core
  LABELS io
  TIMEOUT 300)
