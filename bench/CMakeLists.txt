find_package(benchmark REQUIRED)

# splitloop_smoke(<name> EXPECT <regex> COMMAND <program> [args...]): the
# benchmark runs briefly and must exit 0 (its own checks: every counter it
# prints that says something went wrong fails it) and print EXPECT. Nothing
# about time is asserted. (Arguments may not contain ';'.)
function(splitloop_smoke name)
  cmake_parse_arguments(ARG "SERIAL" "EXPECT" "COMMAND" ${ARGN})
  add_test(NAME bench_smoke.${name}
           COMMAND ${CMAKE_COMMAND} -DEXPECT=${ARG_EXPECT} -P ${PROJECT_SOURCE_DIR}/cmake/smoke_test.cmake
                   -- ${ARG_COMMAND})
  set_tests_properties(bench_smoke.${name} PROPERTIES LABELS bench)
  if(ARG_SERIAL)
    set_tests_properties(bench_smoke.${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

add_library(splitloop_bench_support STATIC support/bench_main.cpp)
target_include_directories(splitloop_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(splitloop_bench_support PUBLIC benchmark::benchmark PRIVATE splitloop_warnings)
target_compile_definitions(splitloop_bench_support PUBLIC SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(net_bench net_bench.cpp)
target_link_libraries(net_bench PRIVATE splitloop::net splitloop_bench_support splitloop_warnings)

add_executable(realtime_bench realtime_bench.cpp)
target_link_libraries(realtime_bench PRIVATE splitloop::study splitloop::deploy splitloop_warnings)
target_include_directories(realtime_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(realtime_bench PRIVATE SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(identification_bench identification_bench.cpp)
target_link_libraries(identification_bench PRIVATE splitloop::study splitloop::deploy splitloop_bench_support
                                                   splitloop_warnings)

add_executable(admission_bench admission_bench.cpp)
target_link_libraries(admission_bench PRIVATE splitloop::net splitloop_warnings)
target_include_directories(admission_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(hostile_bench hostile_bench.cpp)
target_link_libraries(hostile_bench PRIVATE splitloop::study splitloop::deploy splitloop_warnings)
target_include_directories(hostile_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hostile_bench PRIVATE SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(SPLITLOOP_BUILD_TESTS)
  splitloop_smoke(net_bench EXPECT "codec_mac/sample +[0-9.]+ +[0-9.]+ +[0-9.]+x"
                  COMMAND $<TARGET_FILE:net_bench> --benchmark_repetitions=3 --benchmark_min_time=0.0005)
  splitloop_smoke(admission_bench EXPECT "now: exact keys, 8-way LRU +300 / 300"
                  COMMAND $<TARGET_FILE:admission_bench> --quick)
  splitloop_smoke(hostile_bench SERIAL EXPECT "accepted beyond them: 0[^0-9]"
                  COMMAND $<TARGET_FILE:hostile_bench> --quick)
  splitloop_smoke(realtime_bench EXPECT "round trip: splitloop .* raw UDP .* ratio"
                  COMMAND $<TARGET_FILE:realtime_bench> --quick)
  splitloop_smoke(identification_bench EXPECT "identify_30s_log/smart3s2/budget"
                  COMMAND $<TARGET_FILE:identification_bench> --benchmark_repetitions=1
                          --benchmark_filter=smart3s2)
endif()

if(SPLITLOOP_WITH_MUJOCO)
  add_executable(dynamics_bench dynamics_bench.cpp)
  target_link_libraries(dynamics_bench PRIVATE splitloop::plant splitloop::mujoco mujoco::mujoco
                                               splitloop_bench_support splitloop_warnings)
  add_executable(control_bench control_bench.cpp)
  target_link_libraries(control_bench PRIVATE splitloop::study splitloop::deploy splitloop::mujoco mujoco::mujoco
                                              splitloop_bench_support splitloop_warnings)
  if(SPLITLOOP_BUILD_TESTS)
    splitloop_smoke(dynamics_bench EXPECT "rnea/panda +[0-9.]+ +[0-9.]+ +[0-9.]+x"
                    COMMAND $<TARGET_FILE:dynamics_bench> --benchmark_repetitions=3
                            --benchmark_min_time=0.0005)
    splitloop_smoke(control_bench EXPECT "central_step/smart3s2 +[0-9.]+ +[0-9.]+ +[0-9.]+x"
                    COMMAND $<TARGET_FILE:control_bench> --benchmark_repetitions=3
                            --benchmark_min_time=0.0005)
  endif()
endif()

# The motion generator beside Ruckig, when a Ruckig install is on CMAKE_PREFIX_PATH
# (not a Debian package: the peer is optional; bench/README.md says how to build it).
add_executable(motion_bench motion_bench.cpp)
target_link_libraries(motion_bench PRIVATE splitloop::motion splitloop_warnings)
find_package(ruckig QUIET)
if(ruckig_FOUND)
  target_link_libraries(motion_bench PRIVATE ruckig::ruckig)
  target_compile_definitions(motion_bench PRIVATE SPLITLOOP_HAVE_RUCKIG)
endif()
if(SPLITLOOP_BUILD_TESTS)
  splitloop_smoke(motion_bench EXPECT "solved: 300 of 300. end state off by > 1e-8: 0 .*limits exceeded: 0"
                  COMMAND $<TARGET_FILE:motion_bench> --quick)
  # the binding's cost beside numpy's (the system python3, the built package)
  if(SPLITLOOP_WITH_PYTHON AND NOT SPLITLOOP_SANITIZE)
    splitloop_smoke(python_bench EXPECT "ratio rnea / add: [0-9.]+x"
                    COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${SPLITLOOP_PYTHON_DIR}
                            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.py --quick)
  endif()
endif()
