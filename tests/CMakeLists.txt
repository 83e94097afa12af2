find_package(GTest REQUIRED)
include(GoogleTest)

add_library(splitloop_test_support INTERFACE)
target_include_directories(splitloop_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(splitloop_test_support INTERFACE
  SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(splitloop_test_support INTERFACE GTest::gmock GTest::gtest GTest::gtest_main
                      splitloop::rt)

# A test's time limit: the sanitizers run everything 3-10x slower (the
# simulation-heavy tuning claims take ~6 min under the thread sanitizer).
if(SPLITLOOP_SANITIZE)
  set(splitloop_test_timeout 1500)
else()
  set(splitloop_test_timeout 300)
endif()

# splitloop_test(<name> SOURCES ... LIBS ...): one gtest binary, tests discovered by CTest.
# Labels (ctest -L / the test presets): `process` for the SERIAL binaries (real
# processes in real time, seconds each), `unit` for the others; the Python
# tests are `python`, the model check `model`, the benchmarks' smoke runs `bench`.
function(splitloop_test name)
  cmake_parse_arguments(ARG "SERIAL" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE splitloop_test_support splitloop_warnings ${ARG_LIBS})
  set(label unit)
  if(ARG_SERIAL)
    set(serial RUN_SERIAL TRUE)
    set(label process)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${splitloop_test_timeout}
                       LABELS ${label} ${serial})
endfunction()

# A binary whose tests count allocations has support/alloc_hook.cpp among its
# sources (it replaces the global operator new).
splitloop_test(motion_tests
  SOURCES motion/otg_test.cpp motion/cases_test.cpp support/alloc_hook.cpp
  LIBS splitloop::motion)

splitloop_test(dynamics_tests
  SOURCES dynamics/smart3s2_closed_form_test.cpp dynamics/properties_test.cpp
          dynamics/urdf_test.cpp dynamics/urdf_hostile_test.cpp
          dynamics/urdf_write_test.cpp dynamics/regressor_test.cpp dynamics/units_test.cpp
  LIBS splitloop::dynamics)

splitloop_test(plant_tests
  SOURCES plant/energy_test.cpp plant/simulated_robot_test.cpp plant/uncertainty_test.cpp
  LIBS splitloop::plant)

splitloop_test(control_tests
  SOURCES control/reference_test.cpp control/trajectory_test.cpp control/sosm_test.cpp control/estimator_test.cpp
          control/path_test.cpp support/alloc_hook.cpp
  LIBS splitloop::control)
# the controller in the system it runs in: placements side by side, goals
# through the nodes, a stream in the co-simulation
splitloop_test(control_system_tests
  SOURCES control/controllers_test.cpp control/goals_test.cpp
  LIBS splitloop::study splitloop::deploy)

splitloop_test(identification_tests
  SOURCES identification/identification_test.cpp
  LIBS splitloop::identification)

splitloop_test(tuning_tests
  SOURCES tuning/gains_test.cpp
  LIBS splitloop::tuning)

splitloop_test(net_tests
  SOURCES net/channel_test.cpp net/netem_test.cpp net/wire_test.cpp net/auth_test.cpp net/message_types_test.cpp net/steering_test.cpp net/key_file_test.cpp
          net/admission_test.cpp support/alloc_hook.cpp
  LIBS splitloop::net)

splitloop_test(link_tests
  SOURCES link/handover_test.cpp link/goal_server_test.cpp link/mc_link_test.cpp link/rc_link_test.cpp
  LIBS splitloop::link)

splitloop_test(rt_tests
  SOURCES rt/periodic_test.cpp
  LIBS splitloop::rt)

splitloop_test(node_tests
  SOURCES node/nodes_test.cpp node/sender_test.cpp node/model_guard_test.cpp
  LIBS splitloop::runtime)
# the nodes in a whole run: the co-simulation and the guard, from scenarios
splitloop_test(cosim_tests
  SOURCES cosim/cosim_test.cpp cosim/safety_test.cpp cosim/model_guard_test.cpp cosim/replicas_test.cpp
  LIBS splitloop::study splitloop::deploy)

# a scenario read, run, written and studied: one binary for the four modules
# above cosim (scenario, results, study, deploy), a folder each
splitloop_test(scenario_tests
  SOURCES scenario/scenario_test.cpp scenario/scenario_input_test.cpp scenario/yaml_reader_test.cpp
          scenario/trajectory_scenario_test.cpp scenario/network_keys_test.cpp
          results/metrics_test.cpp results/outputs_test.cpp
          study/sweep_test.cpp study/identification_path_test.cpp study/tuning_claims_test.cpp
          study/prismatic_test.cpp study/rest_test.cpp
          deploy/deploy_test.cpp
  LIBS splitloop::study splitloop::deploy)

splitloop_test(monitor_tests
  SOURCES monitor/monitor_test.cpp monitor/health_test.cpp monitor/counter_tables_test.cpp
  LIBS splitloop::monitor splitloop::results PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

if(SPLITLOOP_WITH_DDS)
  splitloop_test(dds_tests
    SOURCES dds/dds_bridge_test.cpp dds/dds_trajectory_test.cpp
    LIBS splitloop::dds CycloneDDS::ddsc)
  target_include_directories(dds_tests PRIVATE ${SPLITLOOP_DDS_GENERATED})
endif()

# Every real-time entry point, counted: the parts, then the runtimes' loops.
splitloop_test(runtime_noalloc_tests
  SOURCES runtime/noalloc_test.cpp runtime/noalloc_runtime_test.cpp support/alloc_hook.cpp
  LIBS splitloop::study splitloop::deploy)

if(SPLITLOOP_WITH_MUJOCO)
  splitloop_test(mujoco_plant_tests
    SOURCES mujoco/mujoco_plant_test.cpp
    LIBS splitloop::study splitloop::deploy)
  # our dynamics against MuJoCo's, joint type by joint type
  splitloop_test(mujoco_oracle_tests
    SOURCES mujoco/mujoco_oracle_test.cpp
    LIBS splitloop::dynamics splitloop::mujoco)
endif()

splitloop_test(cli_tests
  SOURCES apps/model_command_test.cpp apps/plan_command_test.cpp apps/experiment_commands_test.cpp
          apps/identification_commands_test.cpp apps/output_paths_test.cpp apps/networks_command_test.cpp
          study/table2_claims_test.cpp
  LIBS splitloop::dynamics nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE SPLITLOOP_BIN="$<TARGET_FILE:splitloop>"
                                              SPLITLOOP_PROJECT_VERSION="${PROJECT_VERSION}")
add_dependencies(cli_tests splitloop)

# Real processes over real sockets on 127.0.0.1 (slow: seconds each, run in
# real time). SERIAL: alone, so that no other test competes for the two cores
# while they measure timing.
splitloop_test(process_tests SERIAL
  SOURCES process/loopback_test.cpp process/hostile_test.cpp process/protocol_test.cpp process/rc_protocol_test.cpp
          process/fault_test.cpp process/standby_test.cpp process/monitor_process_test.cpp
          process/first_hour_test.cpp process/goals_process_test.cpp process/model_guard_process_test.cpp
          process/impairment_test.cpp
  LIBS splitloop::study splitloop::deploy nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_definitions(process_tests PRIVATE SPLITLOOP_BIN="$<TARGET_FILE:splitloop>")
add_dependencies(process_tests splitloop)
# GCC 12 under the sanitizers at -O2 reports libstdc++'s own std::regex
# internals as maybe-uninitialized (a false positive in <bits/std_function.h>);
# the Prometheus text checker (support/prometheus_text.hpp) uses std::regex.
if(SPLITLOOP_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(monitor_tests PRIVATE -Wno-maybe-uninitialized)
  target_compile_options(process_tests PRIVATE -Wno-maybe-uninitialized)
endif()
if(SPLITLOOP_WITH_DDS)
  splitloop_test(dds_process_tests SERIAL
    SOURCES process/dds_process_test.cpp
    LIBS splitloop::study splitloop::deploy splitloop::dds CycloneDDS::ddsc nlohmann_json::nlohmann_json)
  target_include_directories(dds_process_tests PRIVATE ${SPLITLOOP_DDS_GENERATED})
  target_compile_definitions(dds_process_tests PRIVATE SPLITLOOP_BIN="$<TARGET_FILE:splitloop>")
  add_dependencies(dds_process_tests splitloop)
endif()

# Python tests (Debian's pytest for the system python3): `splitloop plan`
# against a linear program (scipy)
add_test(NAME python.plan_lp
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/motion/test_plan_lp.py)
set_tests_properties(python.plan_lp PROPERTIES
  ENVIRONMENT "SPLITLOOP_BIN=$<TARGET_FILE:splitloop>" TIMEOUT 600 LABELS python)

# the wire codec's golden bytes are the independent encoder's (tools/wire_golden.py)
add_test(NAME python.wire_golden
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/net/test_wire_golden.py)
set_tests_properties(python.wire_golden PROPERTIES
  ENVIRONMENT "SPLITLOOP_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 60 LABELS python)

# The RC's handshake, session and hand-over, model-checked exhaustively (spin)
# (its exit code and its verdict both count: cmake/smoke_test.cmake)
add_test(NAME model.handover
         COMMAND ${CMAKE_COMMAND} "-DEXPECT=states explored, 0 errors"
                 -P ${PROJECT_SOURCE_DIR}/cmake/smoke_test.cmake
                 -- ${PROJECT_SOURCE_DIR}/scripts/model-check ${PROJECT_SOURCE_DIR}/docs/handover.pml)
set_tests_properties(model.handover PROPERTIES TIMEOUT 600 LABELS model)

# the Python bindings against the C++ they wrap (through the program)
if(SPLITLOOP_WITH_PYTHON AND NOT SPLITLOOP_SANITIZE)
  add_test(NAME python.bindings
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/python/test_bindings.py)
  set_tests_properties(python.bindings PROPERTIES TIMEOUT 600 LABELS python
    ENVIRONMENT "PYTHONPATH=${SPLITLOOP_PYTHON_DIR};SPLITLOOP_BIN=$<TARGET_FILE:splitloop>;SPLITLOOP_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The house rule: no function in src/, apps/ or python/ longer than 120 lines
# (docs/design.md, "Where to make a change")
add_test(NAME house.function_lengths
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/function_lengths.py --max 120
                 ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/apps ${PROJECT_SOURCE_DIR}/python)
set_tests_properties(house.function_lengths PROPERTIES TIMEOUT 60 LABELS unit)

# The other house rules (tools/house.py): no source file over 500 lines, no
# C++ file clang-format would change, no doc naming a file that is not there
# or a module graph that is not CMake's, no include of a module the includer
# does not depend on
foreach(check files format docs deps)
  add_test(NAME house.${check} COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/house.py ${check})
  set_tests_properties(house.${check} PROPERTIES TIMEOUT 120 LABELS unit)
endforeach()

# Each component of the installed package links alone (tests/package/
# components.sh: a consumer per component, the whole archive linked). Not
# under the sanitizers: their libraries need their runtime to link.
if(NOT SPLITLOOP_SANITIZE)
  add_test(NAME house.components
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/components.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(house.components PROPERTIES TIMEOUT 600 LABELS package)
endif()
