# The Python bindings (docs/python.md): pybind11 for Debian's /usr/bin/python3
# and numpy. Built into build/<preset>/python/splitloop/ (tests run from
# there), installed into PREFIX/lib/python3/dist-packages/splitloop/ (Debian's
# layout): PYTHONPATH=PREFIX/lib/python3/dist-packages python3 -c "import splitloop".
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the bindings are built for")
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

pybind11_add_module(_splitloop MODULE module.cpp bind_runs.cpp bind_study.cpp bind_motion.cpp)
target_link_libraries(_splitloop PRIVATE splitloop::dynamics splitloop::motion splitloop::study
                                         splitloop::link)
set(SPLITLOOP_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
set_target_properties(_splitloop PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${SPLITLOOP_PYTHON_DIR}/splitloop)
foreach(f __init__.py __init__.pyi py.typed)
  configure_file(splitloop/${f} ${SPLITLOOP_PYTHON_DIR}/splitloop/${f} COPYONLY)
endforeach()

install(TARGETS _splitloop LIBRARY DESTINATION lib/python3/dist-packages/splitloop)
install(FILES splitloop/__init__.py splitloop/__init__.pyi splitloop/py.typed
        DESTINATION lib/python3/dist-packages/splitloop)
