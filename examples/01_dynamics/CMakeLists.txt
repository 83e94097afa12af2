cmake_minimum_required(VERSION 3.16)
project(dynamics_example LANGUAGES CXX)
find_package(splitloop 0.2 CONFIG REQUIRED)
add_executable(dynamics_example main.cpp)
target_link_libraries(dynamics_example PRIVATE splitloop::dynamics)
target_compile_features(dynamics_example PRIVATE cxx_std_20)
# the shipped robots, for the default argument
target_compile_definitions(dynamics_example PRIVATE SPLITLOOP_DATA_DIR="${splitloop_DATA_DIR}")
