# Peers: other engines that tests use as oracles and benchmarks run beside
# splitloop. Never linked into the splitloop libraries or the app.
find_package(mujoco QUIET)
if(mujoco_FOUND)
  add_library(splitloop_mujoco_peer STATIC mujoco/mujoco_peer.cpp)
  target_include_directories(splitloop_mujoco_peer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(splitloop_mujoco_peer PUBLIC mujoco::mujoco splitloop::core
                        PRIVATE splitloop_warnings)
  set(SPLITLOOP_HAVE_MUJOCO ON PARENT_SCOPE)
else()
  message(WARNING "MuJoCo not found (apt-get install libmujoco-dev libqhull-dev): "
                  "the MuJoCo oracle tests and benchmark rows are skipped")
  set(SPLITLOOP_HAVE_MUJOCO OFF PARENT_SCOPE)
endif()
