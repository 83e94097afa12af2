cmake_minimum_required(VERSION 3.25)
project(splitloop VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(SPLITLOOP_WERROR "Treat compiler warnings as errors" OFF)
option(SPLITLOOP_NATIVE "Compile with -march=native (not portable)" OFF)
option(SPLITLOOP_BUILD_TESTS "Build the test suite" ON)
option(SPLITLOOP_BUILD_BENCH "Build the benchmarks" ON)
option(SPLITLOOP_WITH_MUJOCO "Build splitloop::mujoco: the true plant stepped by MuJoCo (plant.engine: mujoco)" ON)
option(SPLITLOOP_WITH_DDS "Build splitloop::dds: the bridge to DDS / ROS 2 topics (Cyclone DDS)" ON)
option(SPLITLOOP_BUILD_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)
option(SPLITLOOP_WITH_PYTHON "Build the Python bindings (pybind11, /usr/bin/python3; docs/python.md)" ON)
set(SPLITLOOP_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Library dependencies: Debian packages only, nothing is fetched.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # the metrics endpoint
find_package(Threads REQUIRED)
if(SPLITLOOP_WITH_MUJOCO)
  find_package(mujoco QUIET)
  if(NOT mujoco_FOUND)
    message(FATAL_ERROR "SPLITLOOP_WITH_MUJOCO is ON but MuJoCo was not found: "
                        "apt-get install libmujoco-dev libqhull-dev (scripts/setup does), "
                        "or configure with -DSPLITLOOP_WITH_MUJOCO=OFF")
  endif()
endif()
if(SPLITLOOP_WITH_DDS)
  find_package(CycloneDDS QUIET)
  find_program(SPLITLOOP_IDLC idlc)
  if(NOT CycloneDDS_FOUND OR NOT SPLITLOOP_IDLC)
    message(FATAL_ERROR "SPLITLOOP_WITH_DDS is ON but Cyclone DDS (or its IDL compiler idlc) "
                        "was not found: apt-get install cyclonedds-dev cyclonedds-tools "
                        "(scripts/setup does), or configure with -DSPLITLOOP_WITH_DDS=OFF")
  endif()
  enable_language(C)  # idlc writes the message types in C
endif()
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

add_library(splitloop_warnings INTERFACE)
target_compile_options(splitloop_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                    -Wnon-virtual-dtor -Wconversion-null)
if(SPLITLOOP_WERROR)
  target_compile_options(splitloop_warnings INTERFACE -Werror)
endif()
if(SPLITLOOP_NATIVE)
  add_compile_options(-march=native)
endif()
if(SPLITLOOP_SANITIZE)
  add_compile_options(-fsanitize=${SPLITLOOP_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SPLITLOOP_SANITIZE})
endif()
if(SPLITLOOP_BUILD_FUZZ)
  # coverage instrumentation everywhere; the fuzz targets add libFuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# splitloop_module(<name> SOURCES ... DEPS ... PRIVATE_DEPS ... [PACKAGE ...]
#                  [PC_REQUIRES ...] [PC_LIBS ...]): one library per folder of src/,
# installed and exported as splitloop::<name>. What a user of this module alone
# needs, for the installed package (cmake/install.cmake): PACKAGE, the
# find_dependency() arguments of its external dependencies, one per ';'-list
# entry ("urdfdom", "PkgConfig;libsodium" as "PKG libsodium"); PC_REQUIRES,
# their pkg-config names; PC_LIBS, link flags of those that have none. Its
# splitloop modules come from DEPS and PRIVATE_DEPS.
function(splitloop_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS;PACKAGE;PC_REQUIRES;PC_LIBS" ${ARGN})
  add_library(splitloop_${name} STATIC ${ARG_SOURCES})
  add_library(splitloop::${name} ALIAS splitloop_${name})
  set_target_properties(splitloop_${name} PROPERTIES EXPORT_NAME ${name}
                                                     POSITION_INDEPENDENT_CODE ON)
  target_include_directories(splitloop_${name}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(splitloop_${name} PUBLIC ${ARG_DEPS}
                        PRIVATE $<BUILD_INTERFACE:splitloop_warnings> ${ARG_PRIVATE_DEPS})
  set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULES splitloop_${name})
  splitloop_module_package(${name} "${ARG_DEPS};${ARG_PRIVATE_DEPS}" "${ARG_PACKAGE}"
                           "${ARG_PC_REQUIRES}" "${ARG_PC_LIBS}")
endfunction()

# Records what the installed package needs to offer module <name> alone.
function(splitloop_module_package name deps package pc_requires pc_libs)
  set(modules "")
  foreach(d IN LISTS deps)
    if(d MATCHES "^splitloop::(.+)$")
      list(APPEND modules ${CMAKE_MATCH_1})
    endif()
  endforeach()
  set_property(GLOBAL PROPERTY SPLITLOOP_MODULE_${name}_MODULES "${modules}")
  set_property(GLOBAL PROPERTY SPLITLOOP_MODULE_${name}_PACKAGE "${package}")
  set_property(GLOBAL PROPERTY SPLITLOOP_MODULE_${name}_PC_REQUIRES "${pc_requires}")
  set_property(GLOBAL PROPERTY SPLITLOOP_MODULE_${name}_PC_LIBS "${pc_libs}")
  set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULE_NAMES ${name})
endfunction()

add_subdirectory(src)
add_subdirectory(apps)
# (not under the sanitizers: /usr/bin/python3 cannot load an instrumented module
# without their runtime preloaded)
if(SPLITLOOP_WITH_PYTHON AND NOT SPLITLOOP_SANITIZE)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(SPLITLOOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPLITLOOP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SPLITLOOP_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
