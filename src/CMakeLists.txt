# One library per module; each depends only on the modules above it:
# core -> robot -> motion -> dynamics -> plant [-> mujoco] -> control -> identification -> tuning
# -> net -> rt -> node -> link -> runtime -> cosim -> monitor [-> dds]
# -> scenario -> results -> study -> deploy
# (monitor: what watches a running runtime; dds: the optional bridge that carries what
# monitor sees to DDS / ROS 2 topics; scenario onwards: experiments and deployments).

add_library(splitloop_core INTERFACE)
add_library(splitloop::core ALIAS splitloop_core)
set_target_properties(splitloop_core PROPERTIES EXPORT_NAME core)
target_include_directories(splitloop_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(splitloop_core INTERFACE Eigen3::Eigen)
set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULES splitloop_core)
splitloop_module_package(core "" "Eigen3 3.3 NO_MODULE" "eigen3" "")

# the hardware interface: what the RC drives (the simulated plant, a driver)
add_library(splitloop_robot INTERFACE)
add_library(splitloop::robot ALIAS splitloop_robot)
set_target_properties(splitloop_robot PROPERTIES EXPORT_NAME robot)
target_link_libraries(splitloop_robot INTERFACE splitloop::core)
set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULES splitloop_robot)
splitloop_module_package(robot "splitloop::core" "" "" "")

# online trajectory generation: time-optimal jerk-limited motion to a target
splitloop_module(motion
  SOURCES motion/joint_profile.cpp motion/otg.cpp motion/cases.cpp motion/path.cpp
  DEPS splitloop::core)

splitloop_module(dynamics
  SOURCES dynamics/model.cpp dynamics/algorithms.cpp dynamics/urdf.cpp dynamics/urdf_check.cpp dynamics/urdf_plausibility.cpp
          dynamics/urdf_write.cpp dynamics/regressor.cpp dynamics/units.cpp
  DEPS splitloop::core
  PRIVATE_DEPS urdfdom::urdfdom_model console_bridge::console_bridge tinyxml
  PACKAGE urdfdom console_bridge
  PC_REQUIRES urdfdom console_bridge tinyxml)

splitloop_module(plant
  SOURCES plant/simulated_robot.cpp plant/uncertainty.cpp
  DEPS splitloop::dynamics splitloop::robot)

if(SPLITLOOP_WITH_MUJOCO)
  splitloop_module(mujoco
    SOURCES mujoco/mujoco_physics.cpp mujoco/oracle.cpp
    DEPS splitloop::plant
    PRIVATE_DEPS mujoco::mujoco
    PACKAGE mujoco
    PC_LIBS -lmujoco)  # Debian's MuJoCo has no .pc file
endif()

splitloop_module(control
  SOURCES control/reference.cpp control/trajectory.cpp control/velocity_estimator.cpp
          control/laws.cpp control/controller.cpp control/held_term_bound.cpp
  DEPS splitloop::dynamics splitloop::motion)

splitloop_module(identification
  SOURCES identification/filter.cpp identification/base_parameters.cpp identification/identify.cpp
          identification/realise.cpp identification/excitation.cpp
  DEPS splitloop::control)

splitloop_module(tuning
  SOURCES tuning/gains.cpp tuning/model_guard.cpp
  DEPS splitloop::control splitloop::plant)

splitloop_module(net
  SOURCES net/channel.cpp net/delay_files.cpp net/wire.cpp net/payload.cpp net/auth.cpp net/udp.cpp net/admission.cpp
  DEPS splitloop::core PkgConfig::SODIUM
  PACKAGE "PKG SODIUM libsodium"
  PC_REQUIRES libsodium)




splitloop_module(rt
  SOURCES rt/periodic.cpp rt/child_process.cpp
  DEPS splitloop::core Threads::Threads
  PACKAGE Threads
  PC_LIBS -pthread)

# the RC and MC step functions and what a run leaves
splitloop_module(node
  SOURCES node/nodes.cpp node/run_record.cpp node/goals.cpp node/model_guard.cpp
  DEPS splitloop::control splitloop::net splitloop::plant splitloop::robot)

# each side's protocol: handshake, sessions, the checks of every datagram, the hand-over
splitloop_module(link
  SOURCES link/receive_counters.cpp link/session.cpp link/rc_link.cpp link/mc_link.cpp
          link/handover.cpp link/rc_session.cpp link/goal_server.cpp link/commander.cpp
  DEPS splitloop::node splitloop::net splitloop::rt)

# the real-time MC and RC: their loops, transport and live figures
splitloop_module(runtime
  SOURCES runtime/transport.cpp runtime/rc_runtime.cpp runtime/mc_runtime.cpp
          runtime/mc_server.cpp runtime/telemetry.cpp runtime/goal_port.cpp runtime/path_inbox.cpp
  DEPS splitloop::link splitloop::rt)

# the virtual-time co-simulation of robot, RC, MC and network
splitloop_module(cosim
  SOURCES cosim/cosim.cpp
  DEPS splitloop::node)

splitloop_module(monitor
  SOURCES monitor/prometheus.cpp monitor/metrics_server.cpp monitor/state_stream.cpp
          monitor/health.cpp
  DEPS splitloop::runtime nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS PkgConfig::HTTPLIB
  PACKAGE "nlohmann_json 3" "PKG HTTPLIB cpp-httplib"
  PC_REQUIRES nlohmann_json cpp-httplib)

if(SPLITLOOP_WITH_DDS)
  # the ROS 2 message types (dds/ros2_msgs.idl), compiled to C by Cyclone DDS's idlc
  set(SPLITLOOP_DDS_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/dds CACHE INTERNAL "")
  add_custom_command(
    OUTPUT ${SPLITLOOP_DDS_GENERATED}/ros2_msgs.c ${SPLITLOOP_DDS_GENERATED}/ros2_msgs.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${SPLITLOOP_DDS_GENERATED}
    COMMAND ${SPLITLOOP_IDLC} -o ${SPLITLOOP_DDS_GENERATED} ${CMAKE_CURRENT_SOURCE_DIR}/dds/ros2_msgs.idl
    DEPENDS dds/ros2_msgs.idl
    COMMENT "idlc: the ROS 2 message types")
  add_library(splitloop_dds_types OBJECT ${SPLITLOOP_DDS_GENERATED}/ros2_msgs.c)
  set_target_properties(splitloop_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(splitloop_dds_types PRIVATE CycloneDDS::ddsc)
  splitloop_module(dds
    SOURCES dds/bridge.cpp $<TARGET_OBJECTS:splitloop_dds_types>
    DEPS splitloop::monitor
    PRIVATE_DEPS CycloneDDS::ddsc
    PACKAGE CycloneDDS
    PC_REQUIRES CycloneDDS)
  target_include_directories(splitloop_dds PRIVATE ${SPLITLOOP_DDS_GENERATED})
endif()

# scenarios (YAML), the system builder, paths: from a description to the parts of a run
splitloop_module(scenario
  SOURCES scenario/yaml_reader.cpp scenario/yaml_file.cpp scenario/paths.cpp scenario/waypoints.cpp scenario/scenario.cpp scenario/read_arm.cpp scenario/read_reference.cpp
          scenario/read_control.cpp scenario/read_safety.cpp scenario/read_network.cpp
          scenario/system.cpp scenario/tuning_problem.cpp
  DEPS splitloop::runtime splitloop::cosim splitloop::tuning yaml-cpp
  PACKAGE yaml-cpp
  PC_REQUIRES yaml-cpp)
# data_path: the source tree's files, for a program run from the build tree
target_compile_definitions(splitloop_scenario PRIVATE SPLITLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(SPLITLOOP_WITH_MUJOCO)
  target_link_libraries(splitloop_scenario PUBLIC splitloop::mujoco)
  set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULE_scenario_MODULES mujoco)
  target_compile_definitions(splitloop_scenario PRIVATE SPLITLOOP_WITH_MUJOCO=1)
endif()

# what runs leave and what they measured: logs, summaries, metrics
splitloop_module(results
  SOURCES results/outputs.cpp results/log_file.cpp results/metrics.cpp results/realtime_results.cpp results/plots.cpp
  DEPS splitloop::scenario nlohmann_json::nlohmann_json
  PACKAGE "nlohmann_json 3"
  PC_REQUIRES nlohmann_json)

# what is done with scenarios: runs, sweeps, Table 2, identification and tuning files, init
splitloop_module(study
  SOURCES study/runner.cpp study/sweep.cpp study/networks.cpp study/table2.cpp study/table2_results.cpp
          study/table2_report.cpp study/table2_studies.cpp study/tuning_io.cpp study/identification_io.cpp study/init.cpp
          study/identification_path.cpp
  DEPS splitloop::results splitloop::identification splitloop::tuning Threads::Threads
  PACKAGE Threads)

# the MC's and the RC's configuration files
splitloop_module(deploy
  SOURCES deploy/deploy.cpp
  DEPS splitloop::results)

# splitloop::splitloop: all of it
add_library(splitloop_all INTERFACE)
add_library(splitloop::splitloop ALIAS splitloop_all)
set_target_properties(splitloop_all PROPERTIES EXPORT_NAME splitloop)
target_link_libraries(splitloop_all INTERFACE splitloop::study splitloop::deploy splitloop::monitor)
if(SPLITLOOP_WITH_DDS)
  target_link_libraries(splitloop_all INTERFACE splitloop::dds)
endif()
set_property(GLOBAL APPEND PROPERTY SPLITLOOP_MODULES splitloop_all)
set(splitloop_all_modules study deploy monitor)
if(SPLITLOOP_WITH_DDS)
  list(APPEND splitloop_all_modules dds)
endif()
# "splitloop" is the component (and .pc) of everything
splitloop_module_package(splitloop "" "" "" "")
set_property(GLOBAL PROPERTY SPLITLOOP_MODULE_splitloop_MODULES "${splitloop_all_modules}")
