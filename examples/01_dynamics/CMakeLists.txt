cmake_minimum_required(VERSION 3.16)
project(dynamics_example LANGUAGES CXX)
# one module: only what it needs is looked for (not libsodium, MuJoCo or DDS)
find_package(splitloop 0.2 CONFIG REQUIRED COMPONENTS dynamics)
foreach(package mujoco CycloneDDS yaml-cpp SODIUM HTTPLIB)
  if(${package}_FOUND)  # scripts/examples builds this: the component must stay lean
    message(FATAL_ERROR "find_package(splitloop COMPONENTS dynamics) looked for ${package}")
  endif()
endforeach()
add_executable(dynamics_example main.cpp)
target_link_libraries(dynamics_example PRIVATE splitloop::dynamics)
target_compile_features(dynamics_example PRIVATE cxx_std_20)
# the shipped robots, for the default argument
target_compile_definitions(dynamics_example PRIVATE SPLITLOOP_DATA_DIR="${splitloop_DATA_DIR}")
