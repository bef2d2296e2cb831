# Tests of the haptics module: tetdrill_haptics_tests (label haptics). Real-thread runs are short
# (about a second each) because CI also runs them under ThreadSanitizer.
tetdrill_add_gtest(tetdrill_haptics_tests
  SOURCES
    alloc_counter.cpp
    test_lockfree.cpp
    test_force_model.cpp
    test_devices.cpp
    test_hid.cpp
    test_simulator.cpp
    test_step_surface.cpp
    test_live_telemetry.cpp
    test_fault_injection.cpp
    test_timing_guards.cpp
    test_csv_ranges.cpp
    test_virtual_fixture.cpp
    test_burrs.cpp
    test_spin.cpp
    test_drill_sound.cpp
    test_pedal.cpp
    test_drill_model.cpp
    test_shaft_contact.cpp
  LIBS tetdrill_haptics tetdrill_core
  LABELS haptics
  TIMEOUT 240)
