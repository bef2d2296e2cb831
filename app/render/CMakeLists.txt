# tetdrill_render: VTK scene of the drilled bone, shared by `tetdrill render` and the GUI.
add_library(tetdrill_render STATIC
  bone_scene.cpp
  drill_workspace.cpp
  offscreen.cpp
  session.cpp
)
add_library(TetDrill::render ALIAS tetdrill_render)
target_include_directories(tetdrill_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Xlib: offscreen renders open their own X connection (with retries, see offscreen.cpp).
find_package(X11 REQUIRED)
target_link_libraries(tetdrill_render PUBLIC tetdrill_core tetdrill_io ${VTK_LIBRARIES}
  PRIVATE X11::X11 nlohmann_json::nlohmann_json tetdrill_build_options)
set_target_properties(tetdrill_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
vtk_module_autoinit(TARGETS tetdrill_render MODULES ${VTK_LIBRARIES})
# BoneScene's parts (issue 15: one concern per file) and the surface picker of the GUI.
target_sources(tetdrill_render PRIVATE
  camera_presets.cpp
  chunked_surface.cpp
  drill_actor.cpp
  surface_picker.cpp
  surface_shading.cpp
)
