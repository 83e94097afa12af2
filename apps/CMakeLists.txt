# every cmd_<name>.cpp is a command (docs/design.md, "Where to make a change")
file(GLOB splitloop_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/splitloop/cmd_*.cpp)
add_executable(splitloop splitloop/cli.cpp splitloop/cli_studies.cpp splitloop/process.cpp ${splitloop_commands})
target_link_libraries(splitloop PRIVATE splitloop::study splitloop::deploy splitloop::monitor splitloop::motion CLI11::CLI11 nlohmann_json::nlohmann_json
                                        splitloop_warnings)
if(SPLITLOOP_WITH_DDS)
  target_link_libraries(splitloop PRIVATE splitloop::dds)
  target_compile_definitions(splitloop PRIVATE SPLITLOOP_WITH_DDS=1)
endif()
target_include_directories(splitloop PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(splitloop PRIVATE SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             SPLITLOOP_VERSION="${PROJECT_VERSION}")
# The commands parse flags and print: none of their code is hot (the
# libraries do the work), and at -O3 the templates of CLI11 and nlohmann-json
# made them most of the build's time (scripts/demo builds this program alone).
if(CMAKE_BUILD_TYPE MATCHES "Release|RelWithDebInfo")
  target_compile_options(splitloop PRIVATE -O0)
endif()
