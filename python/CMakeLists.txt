# The Python package dhosmc: build/python/dhosmc/{__init__.py, _toml.py, _core.*.so}.
# Use it with PYTHONPATH=build/python (tests) or install it (DHOSMC_PYTHON_INSTALL_DIR).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)  # Debian's, which sees python3-numpy (machine facts)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB DHOSMC_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(dhosmc_python MODULE NO_EXTRAS ${DHOSMC_PY_SOURCES})
set(DHOSMC_PY_DIR ${PROJECT_BINARY_DIR}/python/dhosmc)
set_target_properties(dhosmc_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                                               ${DHOSMC_PY_DIR})
target_link_libraries(dhosmc_python PRIVATE dhosmc)
target_compile_options(dhosmc_python PRIVATE -Wall -Wextra)

# The pure-Python files next to the module, copied at build time.
file(GLOB DHOSMC_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dhosmc/*.py)
set(DHOSMC_PY_COPIES)
foreach(f ${DHOSMC_PY_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${DHOSMC_PY_DIR}/${name} DEPENDS ${f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${DHOSMC_PY_DIR}/${name})
  list(APPEND DHOSMC_PY_COPIES ${DHOSMC_PY_DIR}/${name})
endforeach()
add_custom_target(dhosmc_python_files ALL DEPENDS ${DHOSMC_PY_COPIES})
add_dependencies(dhosmc_python dhosmc_python_files)

# Relative to the install prefix: the default prefix /usr/local gives
# /usr/local/lib/python3.X/dist-packages, which Debian's /usr/bin/python3 searches.
set(DHOSMC_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where the Python package dhosmc is installed (relative: to the prefix)")
install(TARGETS dhosmc_python LIBRARY DESTINATION ${DHOSMC_PYTHON_INSTALL_DIR}/dhosmc)
install(FILES ${DHOSMC_PY_FILES} DESTINATION ${DHOSMC_PYTHON_INSTALL_DIR}/dhosmc)

if(DHOSMC_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
                   PYTHONDONTWRITEBYTECODE=1 OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg
                   DHOSMC_CLI=$<TARGET_FILE:dhosmc_cli> DHOSMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES TIMEOUT 600)
  add_test(NAME python.example_paper
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python
                   PYTHONDONTWRITEBYTECODE=1 ${Python3_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/examples/paper.py ${PROJECT_BINARY_DIR}/paper-controls.png)
endif()
