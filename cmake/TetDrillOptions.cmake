# Build options shared by every TetDrill target, carried by one INTERFACE target that each target
# links PRIVATE (no directory-scoped flags).
add_library(tetdrill_build_options INTERFACE)
add_library(TetDrill::build_options ALIAS tetdrill_build_options)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(tetdrill_build_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
    -Wnon-virtual-dtor -Wno-unused-parameter)
  if(TETDRILL_STRICT)
    target_compile_options(tetdrill_build_options INTERFACE -Werror)
  endif()
endif()

if(TETDRILL_SANITIZER)
  string(REPLACE "," ";" _tetdrill_sans "${TETDRILL_SANITIZER}")
  foreach(_s IN LISTS _tetdrill_sans)
    if(NOT _s MATCHES "^(address|thread|undefined)$")
      message(FATAL_ERROR "TETDRILL_SANITIZER: unknown sanitizer '${_s}' (address|thread|undefined)")
    endif()
  endforeach()
  if("thread" IN_LIST _tetdrill_sans AND "address" IN_LIST _tetdrill_sans)
    message(FATAL_ERROR "TETDRILL_SANITIZER: thread and address cannot be combined")
  endif()
  set(_flag "-fsanitize=${TETDRILL_SANITIZER}")
  target_compile_options(tetdrill_build_options INTERFACE ${_flag} -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(tetdrill_build_options INTERFACE ${_flag})
  message(STATUS "TetDrill: sanitizer build (${TETDRILL_SANITIZER})")
endif()

# Helper: register a GoogleTest executable with labels, a timeout and optionally a RESOURCE_LOCK
# (tests holding the same lock never run at the same time, e.g. those sharing one X server).
function(tetdrill_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT;RESOURCE_LOCK" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main tetdrill_build_options)
  target_compile_definitions(${name} PRIVATE
    TETDRILL_SHARED_DATA="${TETDRILL_SHARED_DATA_DIR}"
    TETDRILL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    TETDRILL_TEST_OUTPUT="${CMAKE_CURRENT_BINARY_DIR}/${name}_out")
  file(MAKE_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/${name}_out")
  # gtest_discover_tests writes PROPERTIES unquoted: a list value would split the key/value pairs.
  list(LENGTH ARG_LABELS _n)
  if(_n GREATER 1)
    message(FATAL_ERROR "tetdrill_add_gtest(${name}): one label per test executable")
  endif()
  set(_lock "")
  if(ARG_RESOURCE_LOCK)
    set(_lock RESOURCE_LOCK ${ARG_RESOURCE_LOCK})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS "${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT} ${_lock}
    WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
endfunction()
