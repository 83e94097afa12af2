# `cmake --install`: the libraries with their exported targets
# (splitloop::splitloop and one per module), the public headers, the
# `splitloop` program, the shipped robots, scenarios and plot scripts, a
# CMake package (find_package(splitloop 0.2 CONFIG REQUIRED)) and a
# pkg-config file (pkg-config --cflags --libs splitloop).

set(SPLITLOOP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/splitloop)
get_property(modules GLOBAL PROPERTY SPLITLOOP_MODULES)
install(TARGETS ${modules} EXPORT splitloopTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(SPLITLOOP_WITH_DDS)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/splitloop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else()  # no bridge library: no header promising one
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/splitloop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN dds EXCLUDE)
endif()
install(EXPORT splitloopTargets NAMESPACE splitloop:: DESTINATION ${SPLITLOOP_CMAKE_DIR})
install(TARGETS splitloop RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/robots ${PROJECT_SOURCE_DIR}/config/experiments
        DESTINATION ${CMAKE_INSTALL_DATADIR}/splitloop/config)
install(FILES ${PROJECT_SOURCE_DIR}/scripts/plot_table2.py ${PROJECT_SOURCE_DIR}/scripts/plot_sweep.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/splitloop/scripts)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples DESTINATION ${CMAKE_INSTALL_DATADIR}/splitloop)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/splitloopConfig.cmake.in
  ${PROJECT_BINARY_DIR}/splitloopConfig.cmake INSTALL_DESTINATION ${SPLITLOOP_CMAKE_DIR}
  PATH_VARS CMAKE_INSTALL_DATADIR)
# 0.x: a minor version may change the API (and the wire protocol)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/splitloopConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/splitloopConfig.cmake
              ${PROJECT_BINARY_DIR}/splitloopConfigVersion.cmake
        DESTINATION ${SPLITLOOP_CMAKE_DIR})

# pkg-config: static libraries, so every dependency is a Requires; the
# prefix is found from the file's own place, so that the tree can move
set(SPLITLOOP_PC_MUJOCO "")
if(SPLITLOOP_WITH_MUJOCO)
  set(SPLITLOOP_PC_MUJOCO " -lsplitloop_mujoco -lmujoco")  # Debian's MuJoCo has no .pc file
endif()
set(SPLITLOOP_PC_DDS "")
set(SPLITLOOP_PC_DDS_REQUIRES "")
if(SPLITLOOP_WITH_DDS)
  set(SPLITLOOP_PC_DDS " -lsplitloop_dds")
  set(SPLITLOOP_PC_DDS_REQUIRES " CycloneDDS")
endif()
file(RELATIVE_PATH SPLITLOOP_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(${PROJECT_SOURCE_DIR}/cmake/splitloop.pc.in ${PROJECT_BINARY_DIR}/splitloop.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/splitloop.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
