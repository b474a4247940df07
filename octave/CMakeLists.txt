# The MEX gateway for Octave (mkoctfile --mex), and the dhosmc_*.m functions, in build/octave/.
# The same dhosmc_mex.cpp builds with MATLAB's mex.
find_program(MKOCTFILE mkoctfile)
if(NOT MKOCTFILE)
  message(STATUS "mkoctfile not found: the Octave MEX gateway is not built")
  return()
endif()
find_program(OCTAVE_CLI octave-cli)
set(DHOSMC_MEX_DIR ${PROJECT_BINARY_DIR}/octave)
set(DHOSMC_MEX ${DHOSMC_MEX_DIR}/dhosmc_mex.mex)
file(GLOB DHOSMC_M_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dhosmc_*.m)
# mkoctfile takes -L/-l flags, not library paths.
get_filename_component(CSDP_DIR ${CSDP_LIBRARY} DIRECTORY)
get_filename_component(SLICOT_DIR ${SLICOT_LIBRARY} DIRECTORY)
set(LAPACK_FLAGS)
foreach(lib ${LAPACK_LIBRARIES})
  get_filename_component(dir ${lib} DIRECTORY)
  get_filename_component(name ${lib} NAME_WE)
  string(REGEX REPLACE "^lib" "" name ${name})
  list(APPEND LAPACK_FLAGS -L${dir} -l${name})
endforeach()
get_target_property(EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_custom_command(
  OUTPUT ${DHOSMC_MEX}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DHOSMC_MEX_DIR}
  COMMAND ${CMAKE_COMMAND} -E env "CXXFLAGS=-O2 -std=c++20 -fPIC" "LDFLAGS=-Wl,--as-needed"
          ${MKOCTFILE} --mex -o ${DHOSMC_MEX} -I${PROJECT_SOURCE_DIR}/include -I${EIGEN_INCLUDE}
          ${CMAKE_CURRENT_SOURCE_DIR}/dhosmc_mex.cpp $<TARGET_FILE:dhosmc_io>
          $<TARGET_FILE:dhosmc_analysis> $<TARGET_FILE:dhosmc_sim> $<TARGET_FILE:dhosmc_design>
          $<TARGET_FILE:dhosmc_core>
          -L$<TARGET_FILE_DIR:tomlplusplus::tomlplusplus> -ltomlplusplus
          -L$<TARGET_FILE_DIR:muparser::muparser> -lmuparser -L${CSDP_DIR} -lsdp
          -L${SLICOT_DIR} -lslicot ${LAPACK_FLAGS} -lm
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${DHOSMC_M_FILES} ${DHOSMC_MEX_DIR}
  DEPENDS dhosmc_mex.cpp ${DHOSMC_LAYERS} ${DHOSMC_M_FILES}
  COMMENT "mkoctfile --mex dhosmc_mex.cpp"
  VERBATIM)
add_custom_target(dhosmc_mex ALL DEPENDS ${DHOSMC_MEX})

install(FILES ${DHOSMC_MEX} ${DHOSMC_M_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/dhosmc/octave)

if(DHOSMC_BUILD_TESTS AND OCTAVE_CLI)
  add_test(NAME octave.mex
           COMMAND ${CMAKE_COMMAND} -E env OPENBLAS_NUM_THREADS=1
                   DHOSMC_SOURCE_DIR=${PROJECT_SOURCE_DIR} DHOSMC_CLI=$<TARGET_FILE:dhosmc_cli>
                   ${OCTAVE_CLI} --no-gui --no-window-system --norc --quiet
                   --path ${DHOSMC_MEX_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_dhosmc.m)
  set_tests_properties(octave.mex PROPERTIES TIMEOUT 300)
  add_test(NAME octave.controller
           COMMAND ${CMAKE_COMMAND} -E env OPENBLAS_NUM_THREADS=1
                   DHOSMC_SOURCE_DIR=${PROJECT_SOURCE_DIR} DHOSMC_CLI=$<TARGET_FILE:dhosmc_cli>
                   ${OCTAVE_CLI} --no-gui --no-window-system --norc --quiet
                   --path ${DHOSMC_MEX_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/test_dhosmc_controller.m)
  set_tests_properties(octave.controller PROPERTIES TIMEOUT 300)
  add_test(NAME octave.example_paper
           COMMAND ${OCTAVE_CLI} --no-gui --no-window-system --norc --quiet --path ${DHOSMC_MEX_DIR}
                   ${PROJECT_SOURCE_DIR}/examples/paper.m
                   ${PROJECT_BINARY_DIR}/paper-controls-octave.png)
  set_tests_properties(octave.example_paper PROPERTIES TIMEOUT 300)
endif()
