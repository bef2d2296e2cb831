# tetdrill-gui: Qt 6 Widgets front end with native-window VTK views (../shared/PLATFORM.md, trap 2).
# VTK::GUISupportQt is built against Qt 5 and must never be linked here.
#
# The windows live in a static library so the in-process GUI tests (tests/app, QtTest) drive the
# same code as the program; main.cpp only parses the command line.
# The headers sit under include/tetdrill/gui/ like every module's; they are listed so that AUTOMOC
# finds their Q_OBJECTs (it only looks next to the sources by itself).
add_library(tetdrill_gui_lib STATIC
  main_window.cpp
  microscope_menu.cpp
  mouse_drill.cpp
  file_actions.cpp
  device_menu.cpp
  automation.cpp
  vtk_view.cpp
  slice_view.cpp
  chart_axes.cpp
  ct_panel.cpp
  stats_panel.cpp
  device_drill.cpp
  structure_watch.cpp
  structure_actions.cpp
  structure_dialog.cpp
  structures_panel.cpp
  audio_cue.cpp
  replay_timeline.cpp
  replay_panel.cpp
  session_recording.cpp
  audio_output.cpp
  burr_rack.cpp
  drill_audio.cpp
  drill_kit.cpp
  include/tetdrill/gui/main_window.h
  include/tetdrill/gui/vtk_view.h
  include/tetdrill/gui/slice_view.h
  include/tetdrill/gui/ct_panel.h
  include/tetdrill/gui/stats_panel.h
  include/tetdrill/gui/device_drill.h
  include/tetdrill/gui/structure_dialog.h
  include/tetdrill/gui/structures_panel.h
  include/tetdrill/gui/audio_cue.h
  include/tetdrill/gui/replay_panel.h
  include/tetdrill/gui/burr_rack.h
  include/tetdrill/gui/drill_audio.h
)
set_target_properties(tetdrill_gui_lib PROPERTIES AUTOMOC ON)
target_include_directories(tetdrill_gui_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tetdrill_gui_lib
  PUBLIC tetdrill_render tetdrill_io tetdrill_haptics tetdrill_core Qt6::Widgets Qt6::Charts
         Qt6::Concurrent Qt6::Multimedia
  PRIVATE tetdrill_versions tetdrill_build_options)

add_executable(tetdrill-gui main.cpp)
target_link_libraries(tetdrill-gui PRIVATE tetdrill_gui_lib tetdrill_versions tetdrill_build_options)
vtk_module_autoinit(TARGETS tetdrill-gui MODULES ${VTK_LIBRARIES})
install(TARGETS tetdrill-gui RUNTIME DESTINATION bin)
