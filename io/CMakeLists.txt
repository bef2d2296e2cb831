# tetdrill_io: the outside world. ITK (CT loading, segmentation), VTK (surfaces, files), TetGen.
# VTK is PUBLIC because vtk_convert.h hands out VTK data sets; ITK and TetGen stay PRIVATE.
# The translation units that include no ITK header: the file readers fuzz/ tests (our CT header
# checks, VTU/VTK meshes, label tables). Debian's ITK 5.2 headers reject clang, which libFuzzer
# needs, so the fuzz preset builds these alone as tetdrill_io_itkfree.
set(_io_itk_free
  src/ct_header_checks.cpp
  src/label_table.cpp
  src/label_volume.cpp
  src/library_messages.cpp
  src/mesh_files.cpp
  src/vtk_convert.cpp
  src/vtk_file_checks.cpp
)
add_library(tetdrill_io STATIC
  ${_io_itk_free}
  src/library_messages_itk.cpp
  src/ct_volume.cpp
  src/image_grid.cpp
  src/itk_image_file.cpp
  src/segmentation.cpp
  src/surface_extraction.cpp
  src/tet_quality.cpp
  src/mesh_fidelity.cpp
  src/tetgen_mesher.cpp
  src/tet_density.cpp
  src/bone_mesher.cpp
  src/ct_carve.cpp
  src/carve_root_peel.cpp
  src/tet_subset.cpp
  src/label_map.cpp
  src/structure_field.cpp
  src/structure_surfaces.cpp
  src/structure_mesh.cpp
  src/cavity_compare.cpp
)
add_library(TetDrill::io ALIAS tetdrill_io)
# ITK 5.2's BinaryContourImageFilter (run by SignedMaurerDistanceMap) offsets a null pointer in
# ConstNeighborhoodIterator::SetPixelPointers while setting up its line offsets: undefined
# behaviour inside ITK's header, never dereferenced. UBSan's pointer-overflow check alone is off
# for the one file that instantiates it; every other check stays on there and everywhere else.
if(TETDRILL_SANITIZER MATCHES "undefined")
  set_source_files_properties(src/structure_field.cpp PROPERTIES
    COMPILE_OPTIONS -fno-sanitize=pointer-overflow)
endif()
find_package(ZLIB REQUIRED)  # completeness check of .nii.gz (ITK's reader does not check)
target_include_directories(tetdrill_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tetdrill_io
  PUBLIC tetdrill_core ${VTK_LIBRARIES}
  PRIVATE ${ITK_LIBRARIES} TetGen::tet ZLIB::ZLIB nlohmann_json::nlohmann_json tetdrill_build_options)
target_include_directories(tetdrill_io PRIVATE ${ITK_INCLUDE_DIRS})
vtk_module_autoinit(TARGETS tetdrill_io MODULES ${VTK_LIBRARIES})

if(TETDRILL_BUILD_FUZZ)
  add_library(tetdrill_io_itkfree STATIC ${_io_itk_free} src/no_itk_messages.cpp)
  target_include_directories(tetdrill_io_itkfree PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(tetdrill_io_itkfree
    PUBLIC tetdrill_core ${VTK_LIBRARIES}
    PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json tetdrill_build_options)
  vtk_module_autoinit(TARGETS tetdrill_io_itkfree MODULES ${VTK_LIBRARIES})
endif()
