# tetdrill-gui: Qt 6 Widgets front end with native-window VTK views (../shared/PLATFORM.md, trap 2).
# VTK::GUISupportQt is built against Qt 5 and must never be linked here.
add_executable(tetdrill-gui
  main.cpp
  main_window.cpp
  vtk_view.cpp
  slice_view.cpp
  ct_panel.cpp
  stats_panel.cpp
)
set_target_properties(tetdrill-gui PROPERTIES AUTOMOC ON)
target_link_libraries(tetdrill-gui PRIVATE tetdrill_render tetdrill_io tetdrill_core
  tetdrill_versions Qt6::Widgets Qt6::Charts Qt6::Concurrent tetdrill_build_options)
vtk_module_autoinit(TARGETS tetdrill-gui MODULES ${VTK_LIBRARIES})
install(TARGETS tetdrill-gui RUNTIME DESTINATION bin)
