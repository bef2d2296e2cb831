# tetdrill_render: VTK scene of the drilled bone, shared by `tetdrill render` and the GUI.
add_library(tetdrill_render STATIC
  scene.cpp
)
target_include_directories(tetdrill_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tetdrill_render PUBLIC tetdrill_core tetdrill_io ${VTK_LIBRARIES} PRIVATE tetdrill_build_options)
vtk_module_autoinit(TARGETS tetdrill_render MODULES ${VTK_LIBRARIES})
