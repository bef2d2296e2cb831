# Installation of data, desktop integration and licences, and CPack (DEB with dpkg-shlibdeps, TGZ).
include(GNUInstallDirs)

install(FILES tetdrill.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications
        RENAME org.tetdrill.TetDrill.desktop)
install(FILES tetdrill.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps
        RENAME org.tetdrill.TetDrill.svg)
install(FILES org.tetdrill.TetDrill.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/60-tetdrill-haptics.rules)
  install(FILES 60-tetdrill-haptics.rules DESTINATION lib/udev/rules.d)
endif()
install(FILES ${CMAKE_SOURCE_DIR}/LICENSE THIRD_PARTY_LICENSES
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/tetdrill)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tetdrill)

set(CPACK_PACKAGE_NAME "tetdrill")
set(CPACK_PACKAGE_VENDOR "TetDrill developers")
set(CPACK_PACKAGE_CONTACT "TetDrill developers <dev@tetdrill.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Surgical bone drilling simulator on tetrahedral meshes")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${CMAKE_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR "DEB;TGZ")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)   # dependencies from dpkg-shlibdeps, not hand-typed
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "TetDrill simulates bone drilling (mastoidectomy, cochlear implantation) on tetrahedral meshes\n\
 built from CT, with sub-tetrahedral erosion (Turini, Ganovelli, Montani 2006), VTK rendering,\n\
 haptic devices and a headless command line.")
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE "${PROJECT_HOMEPAGE_URL}")
# Loaded at run time (dlopen), so dpkg-shlibdeps cannot see them: Qt's xcb platform plugin, and
# for headless rendering (issue 17) Mesa's EGL vendor library, which libglvnd's libEGL (libegl1,
# found by dpkg-shlibdeps) loads, and Mesa's software rasterizer (llvmpipe) that it drives.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "qt6-qpa-plugins, libegl-mesa0, libgl1-mesa-dri")
include(CPack)
