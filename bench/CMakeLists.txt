find_package(benchmark REQUIRED)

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
  add_test(NAME bench_smoke.net_bench COMMAND net_bench --benchmark_repetitions=3 --benchmark_min_time=0.0005)
  set_tests_properties(bench_smoke.net_bench PROPERTIES
    PASS_REGULAR_EXPRESSION "codec_mac/sample +[0-9.]+ +[0-9.]+ +[0-9.]+x")
  add_test(NAME bench_smoke.admission_bench COMMAND admission_bench --quick)
  set_tests_properties(bench_smoke.admission_bench PROPERTIES
    PASS_REGULAR_EXPRESSION "now: exact keys, 8-way LRU +300 / 300")
  add_test(NAME bench_smoke.hostile_bench COMMAND hostile_bench --quick)
  set_tests_properties(bench_smoke.hostile_bench PROPERTIES RUN_SERIAL TRUE
    PASS_REGULAR_EXPRESSION "accepted beyond them: 0;")
  add_test(NAME bench_smoke.realtime_bench COMMAND realtime_bench --quick)
  set_tests_properties(bench_smoke.realtime_bench PROPERTIES
    PASS_REGULAR_EXPRESSION "round trip: splitloop .* raw UDP .* ratio")
  set_tests_properties(bench_smoke.net_bench bench_smoke.admission_bench bench_smoke.hostile_bench
                       bench_smoke.realtime_bench PROPERTIES LABELS bench)
endif()

if(SPLITLOOP_WITH_MUJOCO)
  add_executable(dynamics_bench dynamics_bench.cpp)
  target_link_libraries(dynamics_bench PRIVATE splitloop::plant splitloop::mujoco mujoco::mujoco
                                               splitloop_bench_support splitloop_warnings)
  add_executable(control_bench control_bench.cpp)
  target_link_libraries(control_bench PRIVATE splitloop::study splitloop::deploy splitloop::mujoco mujoco::mujoco
                                              splitloop_bench_support splitloop_warnings)
  if(SPLITLOOP_BUILD_TESTS)
    # Smoke tests: each benchmark runs and prints its ratio table (no timing asserted).
    add_test(NAME bench_smoke.dynamics_bench
             COMMAND dynamics_bench --benchmark_repetitions=3 --benchmark_min_time=0.0005)
    set_tests_properties(bench_smoke.dynamics_bench PROPERTIES
      PASS_REGULAR_EXPRESSION "rnea/panda +[0-9.]+ +[0-9.]+ +[0-9.]+x")
    add_test(NAME bench_smoke.control_bench
             COMMAND control_bench --benchmark_repetitions=3 --benchmark_min_time=0.0005)
    set_tests_properties(bench_smoke.control_bench PROPERTIES
      PASS_REGULAR_EXPRESSION "central_step/smart3s2 +[0-9.]+ +[0-9.]+ +[0-9.]+x")
    set_tests_properties(bench_smoke.dynamics_bench bench_smoke.control_bench PROPERTIES LABELS bench)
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
  add_test(NAME bench_smoke.motion_bench COMMAND motion_bench --quick)
  set_tests_properties(bench_smoke.motion_bench PROPERTIES
    PASS_REGULAR_EXPRESSION "solved: 300 of 300; end state off by > 1e-8: 0 .*limits exceeded: 0"
    LABELS bench)
endif()
