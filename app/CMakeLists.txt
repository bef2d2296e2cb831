# The command line `tetdrill` and the Qt 6 GUI `tetdrill-gui`: the only place that knows every module.
add_subdirectory(render)
add_subdirectory(cli)
if(TETDRILL_WITH_GUI)
  add_subdirectory(gui)
endif()
