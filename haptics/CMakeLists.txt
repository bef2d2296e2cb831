# tetdrill_haptics: devices (virtual, scripted, recording, hidapi), the force loop, the simulator threads.
add_library(tetdrill_haptics STATIC
  src/device.cpp
  src/recording_device.cpp
  src/hid_reports.cpp
  src/hid_device.cpp
  src/hidapi_transport.cpp
  src/force_model.cpp
  src/sample_guard.cpp
  src/timing.cpp
  src/simulator.cpp
  src/simulator_drill.cpp
  src/simulator_live.cpp
  src/step_surface.cpp
  src/step_recording.cpp
  src/stats_json.cpp
  src/device_factory.cpp
  src/virtual_fixture.cpp
  src/burr_catalogue.cpp
  src/spin.cpp
  src/drill_sound.cpp
  src/pedal.cpp
)
add_library(TetDrill::haptics ALIAS tetdrill_haptics)
target_include_directories(tetdrill_haptics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tetdrill_haptics PUBLIC tetdrill_core Threads::Threads
  PRIVATE PkgConfig::HIDAPI nlohmann_json::nlohmann_json tetdrill_build_options)
include(GNUInstallDirs)
target_compile_definitions(tetdrill_haptics PRIVATE
  TETDRILL_PROFILES_SOURCE_DIR="${CMAKE_SOURCE_DIR}/data/devices"
  TETDRILL_PROFILES_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/tetdrill/devices"
  TETDRILL_BURRS_SOURCE_DIR="${CMAKE_SOURCE_DIR}/data/burrs"
  TETDRILL_BURRS_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/tetdrill/burrs")
