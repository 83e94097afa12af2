cmake_minimum_required(VERSION 3.16)
project(driver_owns_loop LANGUAGES CXX)
find_package(splitloop 0.2 CONFIG REQUIRED)
add_executable(driver_owns_loop main.cpp)
target_link_libraries(driver_owns_loop PRIVATE splitloop::splitloop)
target_compile_features(driver_owns_loop PRIVATE cxx_std_20)
target_compile_definitions(driver_owns_loop PRIVATE SPLITLOOP_DATA_DIR="${splitloop_DATA_DIR}")
target_include_directories(driver_owns_loop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)  # rc_example.hpp
