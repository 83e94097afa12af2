cmake_minimum_required(VERSION 3.16)
project(rc_with_driver LANGUAGES CXX)
find_package(splitloop 0.2 CONFIG REQUIRED)
add_executable(rc_with_driver main.cpp)
target_link_libraries(rc_with_driver PRIVATE splitloop::splitloop)
target_compile_features(rc_with_driver PRIVATE cxx_std_20)
target_compile_definitions(rc_with_driver PRIVATE SPLITLOOP_DATA_DIR="${splitloop_DATA_DIR}")
target_include_directories(rc_with_driver PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)  # rc_example.hpp
