# tetdrill_render: VTK scene of the drilled bone, shared by `tetdrill render` and the GUI.
add_library(tetdrill_render STATIC
  bone_scene.cpp
  drill_workspace.cpp
  egl_context.cpp
  offscreen.cpp
  offscreen_egl.cpp
  offscreen_x11.cpp
  recorded_mesh.cpp
  session.cpp
  stereo.cpp
  stereo_glx.cpp
  vtk_error_filter.cpp
)
add_library(TetDrill::render ALIAS tetdrill_render)
target_include_directories(tetdrill_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Xlib: offscreen renders open their own X connection (with retries, see offscreen_x11.cpp).
find_package(X11 REQUIRED)
# GLX: whether the display offers a stereo visual (stereo_glx.cpp).
find_package(OpenGL REQUIRED COMPONENTS EGL GLX)
target_link_libraries(tetdrill_render PUBLIC tetdrill_core tetdrill_io ${VTK_LIBRARIES}
  PRIVATE X11::X11 OpenGL::EGL OpenGL::GLX nlohmann_json::nlohmann_json tetdrill_build_options)
# Offscreen backends (offscreen.h): EGL always; OSMesa when the VTK found has it.
target_compile_definitions(tetdrill_render PRIVATE
  TETDRILL_VTK_HAS_OSMESA=$<BOOL:${TETDRILL_VTK_HAS_OSMESA}>)
set_target_properties(tetdrill_render PROPERTIES POSITION_INDEPENDENT_CODE ON)
vtk_module_autoinit(TARGETS tetdrill_render MODULES ${VTK_LIBRARIES})
# BoneScene's parts (issue 15: one concern per file) and the surface picker of the GUI.
target_sources(tetdrill_render PRIVATE
  camera_presets.cpp
  chunked_surface.cpp
  chunked_surface_smooth.cpp
  surface_arena.cpp
  drill_actor.cpp
  structure_actors.cpp
  surface_picker.cpp
  surface_shading.cpp
  surface_shading_capsules.cpp
  surface_shading_smooth.cpp
)
