# One library per module; each depends only on the modules above it:
# core -> dynamics -> plant -> control -> net -> rt -> node -> experiment.

add_library(splitloop_core INTERFACE)
add_library(splitloop::core ALIAS splitloop_core)
target_include_directories(splitloop_core INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(splitloop_core INTERFACE Eigen3::Eigen)

splitloop_module(dynamics
  SOURCES dynamics/model.cpp dynamics/algorithms.cpp dynamics/urdf.cpp
  DEPS splitloop::core
  PRIVATE_DEPS urdfdom::urdfdom_model console_bridge::console_bridge tinyxml)

splitloop_module(plant
  SOURCES plant/simulated_robot.cpp plant/uncertainty.cpp
  DEPS splitloop::dynamics)
