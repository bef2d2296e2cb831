# Tests of the app module: the render library, `tetdrill render`, tetdrill-gui end to end, the CLI.

# Rendering with no display server (issue 17), label `render`: the image baselines, the render
# library and `tetdrill render`, all through the EGL backend. no_display.cpp unsets DISPLAY for
# the whole executable, and scripts/test.sh runs this label outside xvfb-run, with no retry.
tetdrill_add_gtest(tetdrill_render_tests
  SOURCES
    no_display.cpp
    image_compare.cpp
    test_render.cpp
    test_render_backend.cpp
    test_render_microscope.cpp
    test_render_cli.cpp
    test_surface_shading.cpp
    test_exact_normal_cache.cpp
    test_smooth_rim.cpp
    test_smooth_fold.cpp
    test_smooth_work_counts.cpp
    test_smooth_memo.cpp
    test_smooth_normals.cpp
    test_smooth_unit_normals.cpp
    test_smooth14_shortcuts.cpp
    test_exact14_chunks.cpp
    test_inc14_straight_stroke.cpp
    test_reshade15.cpp
    test_device_session_end.cpp
    test_surface_arena.cpp
    test_drill_workspace.cpp
    test_cli_report_session.cpp
  LIBS tetdrill_render tetdrill_haptics tetdrill_io tetdrill_core nlohmann_json::nlohmann_json
  LABELS render
  TIMEOUT 300)
target_compile_definitions(tetdrill_render_tests PRIVATE
  TETDRILL_CLI_EXE="$<TARGET_FILE:tetdrill>"
  TETDRILL_APP_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
add_dependencies(tetdrill_render_tests tetdrill)

# Tests that need an X display (label app; the test command wraps them in xvfb-run, without one
# they skip): EGL against X11 on the same scenes, tetdrill-gui end to end.
set(TETDRILL_APP_TEST_SOURCES
  image_compare.cpp
  test_render_x11.cpp
  test_render_stereo_x11.cpp
  test_crash_safety.cpp
)
# Xlib: the stereo visual query of test_render_stereo_x11.cpp.
find_package(X11 REQUIRED)
set(TETDRILL_APP_TEST_LIBS tetdrill_render tetdrill_io tetdrill_core X11::X11)
if(TETDRILL_WITH_GUI)
  list(APPEND TETDRILL_APP_TEST_SOURCES test_gui.cpp test_gui_device.cpp test_gui_replay.cpp
       test_gui_microscope.cpp)
endif()
# Other engineers: append CLI tests (e.g. test_cli_drill.cpp) to TETDRILL_APP_TEST_SOURCES above.

tetdrill_add_gtest(tetdrill_app_tests
  SOURCES ${TETDRILL_APP_TEST_SOURCES}
  LIBS ${TETDRILL_APP_TEST_LIBS}
  LABELS app
  TIMEOUT 300
  # One at a time on the X server: Xvfb renders GLX in-process (llvmpipe), and concurrent GL
  # clients made connections fail ("bad X server connection") in a CI run.
  RESOURCE_LOCK xdisplay)
target_compile_definitions(tetdrill_app_tests PRIVATE
  TETDRILL_CLI_EXE="$<TARGET_FILE:tetdrill>"
  TETDRILL_APP_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
add_dependencies(tetdrill_app_tests tetdrill)
if(TETDRILL_WITH_GUI)
  target_compile_definitions(tetdrill_app_tests PRIVATE TETDRILL_GUI_EXE="$<TARGET_FILE:tetdrill-gui>")
  add_dependencies(tetdrill_app_tests tetdrill-gui)
endif()

# Structures at risk through the CLI (issue 12): no display needed, so an executable of its own
# (no X lock); it shares the phantom writers of the io tests.
tetdrill_add_gtest(tetdrill_structures_cli_tests
  SOURCES test_cli_structures.cpp test_cli_recording.cpp ${CMAKE_SOURCE_DIR}/tests/io/phantoms.cpp
          ${CMAKE_SOURCE_DIR}/tests/io/structure_phantom.cpp
  LIBS tetdrill_io tetdrill_core ${ITK_LIBRARIES} nlohmann_json::nlohmann_json
  LABELS app
  TIMEOUT 600)
target_include_directories(tetdrill_structures_cli_tests PRIVATE ${ITK_INCLUDE_DIRS}
  ${CMAKE_SOURCE_DIR}/tests/io)
target_compile_definitions(tetdrill_structures_cli_tests PRIVATE
  TETDRILL_CLI_EXE="$<TARGET_FILE:tetdrill>")
add_dependencies(tetdrill_structures_cli_tests tetdrill)

# `tetdrill drill` end to end (issue 3): a CMake script driving the built CLI; needs no display.
add_test(NAME cli_drill
  COMMAND ${CMAKE_COMMAND} -DTETDRILL=$<TARGET_FILE:tetdrill>
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_drill_out
          -P ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_drill.cmake)
set_tests_properties(cli_drill PROPERTIES LABELS app TIMEOUT 120)

# The GUI's pure logic (replay clock): no display needed.
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_logic_tests
    SOURCES test_replay_timeline.cpp
    LIBS tetdrill_gui_lib
    LABELS app
    TIMEOUT 60)
endif()

# The Device menu in process (QtTest events on the real widgets; needs an X display, else skips).
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_device_tests
    SOURCES test_gui_device_inprocess.cpp test_gui_tilt.cpp image_compare.cpp
    LIBS tetdrill_gui_lib Qt6::Test
    LABELS app
    TIMEOUT 120
    RESOURCE_LOCK xdisplay)
  target_compile_definitions(tetdrill_gui_device_tests PRIVATE
    TETDRILL_APP_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
  vtk_module_autoinit(TARGETS tetdrill_gui_device_tests MODULES ${VTK_LIBRARIES})
endif()

# View ▸ Microscope and View ▸ Stereo in process (issue 13; needs an X display, else skips).
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_microscope_tests
    SOURCES test_gui_microscope_inprocess.cpp test_gui_microscope_mouse.cpp
    LIBS tetdrill_gui_lib Qt6::Test
    LABELS app
    TIMEOUT 120
    RESOURCE_LOCK xdisplay)
  vtk_module_autoinit(TARGETS tetdrill_gui_microscope_tests MODULES ${VTK_LIBRARIES})
endif()

# The CT tab legible at a glance: header rows, histogram labels, dock widths, a baseline.
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_legibility_tests
    SOURCES test_gui_legibility.cpp image_compare.cpp
    LIBS tetdrill_gui_lib Qt6::Test
    LABELS app
    TIMEOUT 120
    RESOURCE_LOCK xdisplay)
  target_compile_definitions(tetdrill_gui_legibility_tests PRIVATE
    TETDRILL_APP_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines")
  vtk_module_autoinit(TARGETS tetdrill_gui_legibility_tests MODULES ${VTK_LIBRARIES})
endif()

# Bad input through the interactive window: error dialogs, and the application carries on.
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_dialog_tests
    SOURCES test_gui_dialogs.cpp
    LIBS tetdrill_gui_lib Qt6::Test
    LABELS app
    TIMEOUT 300
    RESOURCE_LOCK xdisplay)
  vtk_module_autoinit(TARGETS tetdrill_gui_dialog_tests MODULES ${VTK_LIBRARIES})
endif()

# The drill kit in the GUI (issue 13): burr rack, burr changes in recordings, drill sound, pedal.
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_rack_tests
    SOURCES test_gui_rack.cpp
    LIBS tetdrill_gui_lib Qt6::Test nlohmann_json::nlohmann_json
    LABELS app
    TIMEOUT 300
    RESOURCE_LOCK xdisplay)
  vtk_module_autoinit(TARGETS tetdrill_gui_rack_tests MODULES ${VTK_LIBRARIES})
endif()

# Structures at risk in the GUI (issue 12 part 3): the highlight and cue functions need no
# display; the window tests (subprocess and in process) skip without one. Its own executable:
# it links the GUI library and the label-map phantom writers of the io tests.
if(TETDRILL_WITH_GUI)
  tetdrill_add_gtest(tetdrill_gui_structures_tests
    SOURCES test_gui_structures.cpp ${CMAKE_SOURCE_DIR}/tests/io/phantoms.cpp
            ${CMAKE_SOURCE_DIR}/tests/io/structure_phantom.cpp
    LIBS tetdrill_gui_lib Qt6::Test ${ITK_LIBRARIES} nlohmann_json::nlohmann_json
    LABELS app
    TIMEOUT 300
    RESOURCE_LOCK xdisplay)
  target_include_directories(tetdrill_gui_structures_tests PRIVATE ${ITK_INCLUDE_DIRS}
    ${CMAKE_SOURCE_DIR}/tests/io)
  target_compile_definitions(tetdrill_gui_structures_tests PRIVATE
    TETDRILL_GUI_EXE="$<TARGET_FILE:tetdrill-gui>" TETDRILL_CLI_EXE="$<TARGET_FILE:tetdrill>")
  add_dependencies(tetdrill_gui_structures_tests tetdrill-gui tetdrill)
  vtk_module_autoinit(TARGETS tetdrill_gui_structures_tests MODULES ${VTK_LIBRARIES})
endif()

# Burrs, drill speed and pedal through `tetdrill simulate` (issue 13): no display needed.
tetdrill_add_gtest(tetdrill_burrs_cli_tests
  SOURCES test_cli_burrs.cpp
  LIBS nlohmann_json::nlohmann_json
  LABELS app
  TIMEOUT 300)
target_compile_definitions(tetdrill_burrs_cli_tests PRIVATE TETDRILL_CLI_EXE="$<TARGET_FILE:tetdrill>")
add_dependencies(tetdrill_burrs_cli_tests tetdrill)
