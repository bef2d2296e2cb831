# TetDrill: surgical bone drilling on tetrahedral meshes (Turini, Ganovelli, Montani 2006).
# SPDX-License-Identifier: AGPL-3.0-or-later
cmake_minimum_required(VERSION 3.25)

# C is enabled because Debian's VTK 9.1 exports VTK::mpi, which needs MPI::MPI_C (doc/PLATFORM notes).
project(TetDrill VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Surgical bone drilling simulator on tetrahedral meshes"
        HOMEPAGE_URL "https://tetdrill.invalid")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(TETDRILL_WITH_IO "Build tetdrill_io (ITK, VTK, TetGen) and the tetdrill command line" ON)
option(TETDRILL_WITH_HAPTICS "Build tetdrill_haptics (hidapi)" ON)
option(TETDRILL_WITH_GUI "Build the Qt 6 desktop application tetdrill-gui" ON)
option(TETDRILL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TETDRILL_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(TETDRILL_STRICT "Treat compiler warnings as errors" OFF)
option(TETDRILL_BUILD_FUZZ "Build the libFuzzer harnesses in fuzz/ (clang only; preset fuzz)" OFF)
set(TETDRILL_SANITIZER "" CACHE STRING "Sanitizer build: address|thread|undefined|address,undefined (empty: none)")
set_property(CACHE TETDRILL_SANITIZER PROPERTY STRINGS "" address thread undefined "address,undefined")

include(cmake/TetDrillOptions.cmake)

# Where the shared test data lives (read-only; tests only write under the build folder).
set(TETDRILL_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real test data (../shared/data)")

# No Eigen: Debian ITK 5.2 carries its own internal Eigen 3.3.9 in namespace Eigen, and mixing it with
# Debian's Eigen 3.4 in one program violates the ODR (io/src/small_linalg.h has the little we need).
find_package(Threads REQUIRED)

if(TETDRILL_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  enable_testing()
endif()
if(TETDRILL_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "Google Benchmark not found: bench/ is skipped")
    set(TETDRILL_BUILD_BENCH OFF)
  endif()
endif()

# ---- third-party packages for the outer modules ------------------------------------------------
if(TETDRILL_WITH_IO OR TETDRILL_WITH_GUI)
  find_package(MPI COMPONENTS C)   # before VTK: see ../shared/PLATFORM.md, trap 1
  find_package(VTK 9.1 REQUIRED COMPONENTS
    CommonCore CommonDataModel CommonExecutionModel FiltersCore FiltersGeneral FiltersGeometry
    FiltersModeling FiltersSources FiltersExtraction ImagingCore ImagingMorphological ImagingStatistics
    IOXML IOGeometry IOLegacy IOImage RenderingCore RenderingOpenGL2 RenderingFreeType
    RenderingAnnotation InteractionStyle InteractionWidgets)
  find_package(ITK 5.2 REQUIRED COMPONENTS
    ITKCommon ITKIOImageBase ITKIOGDCM ITKIONIFTI ITKIONRRD ITKIOMeta ITKImageGrid ITKImageFunction
    ITKThresholding ITKConnectedComponents ITKBinaryMathematicalMorphology ITKMathematicalMorphology
    ITKLabelMap ITKImageIntensity ITKImageFilterBase ITKDistanceMap ITKGDCM ITKImageStatistics)
  # Headless rendering without an X server (issue 17): an EGL context on Mesa's surfaceless
  # platform (libEGL from libglvnd, headers in libegl-dev; doc/01-architecture.md).
  find_package(OpenGL REQUIRED COMPONENTS EGL)
  # A VTK built with OSMesa renders offscreen by itself; Debian's is not (VTK_USE_X only).
  # Detected from VTK's configuration header rather than assumed.
  get_target_property(_vtk_gl_includes VTK::RenderingOpenGL2 INTERFACE_INCLUDE_DIRECTORIES)
  find_file(TETDRILL_VTK_GL_CONFIGURE_H vtkRenderingOpenGLConfigure.h
    HINTS ${_vtk_gl_includes} NO_DEFAULT_PATH NO_CACHE)
  set(TETDRILL_VTK_HAS_OSMESA OFF)
  if(TETDRILL_VTK_GL_CONFIGURE_H)
    file(STRINGS "${TETDRILL_VTK_GL_CONFIGURE_H}" _vtk_osmesa REGEX "^#define VTK_OPENGL_HAS_OSMESA")
    if(_vtk_osmesa)
      set(TETDRILL_VTK_HAS_OSMESA ON)
    endif()
  endif()
  message(STATUS "VTK with OSMesa (VTK_OPENGL_HAS_OSMESA): ${TETDRILL_VTK_HAS_OSMESA}")
  find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
  find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
  add_library(TetGen::tet UNKNOWN IMPORTED)
  set_target_properties(TetGen::tet PROPERTIES IMPORTED_LOCATION "${TETGEN_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${TETGEN_INCLUDE_DIR}" INTERFACE_COMPILE_DEFINITIONS TETLIBRARY)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3.10 REQUIRED)
endif()
if(TETDRILL_WITH_HAPTICS)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
  find_package(nlohmann_json 3.10 REQUIRED)
endif()
if(TETDRILL_WITH_GUI)
  find_package(Qt6 6.2 REQUIRED COMPONENTS Core Gui Widgets Charts Concurrent Multimedia Test)
endif()

include(cmake/TetDrillVersions.cmake)

add_subdirectory(core)
if(TETDRILL_WITH_IO)
  add_subdirectory(io)
endif()
if(TETDRILL_WITH_HAPTICS)
  add_subdirectory(haptics)
endif()
if(TETDRILL_WITH_IO AND TETDRILL_WITH_HAPTICS)
  add_subdirectory(app)
endif()
if(TETDRILL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(TETDRILL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TETDRILL_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(packaging)
