# The tests of dhosmc::core alone (DHOSMC_CORE_ONLY): the norm, the controllers, the
# differentiator and the window maximum, built with nothing but Eigen and GoogleTest — natively or
# for another architecture (cmake/aarch64-linux-gnu.cmake runs them under qemu-user).
# Without exceptions (DHOSMC_NO_EXCEPTIONS) GoogleTest's EXPECT_THROW cannot be built: the
# embedded example runs the paper's loop instead and checks its result and a refusal itself.
if(DHOSMC_NO_EXCEPTIONS)
  add_executable(dhosmc_core_loop ${PROJECT_SOURCE_DIR}/examples/embedded/core_loop.cpp)
  target_link_libraries(dhosmc_core_loop PRIVATE dhosmc_core)
  add_test(NAME core.loop COMMAND dhosmc_core_loop)
  add_test(NAME core.refusal COMMAND dhosmc_core_loop refuse)
  return()
endif()
# A cross toolchain has no GoogleTest of its own: Debian's sources (/usr/src/googletest) are built.
find_package(GTest QUIET)
if(NOT GTest_FOUND OR CMAKE_CROSSCOMPILING)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${PROJECT_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
endif()
include(GoogleTest)
set(tests ${PROJECT_SOURCE_DIR}/tests)
add_executable(dhosmc_core_tests
  ${tests}/model/homogeneous_norm_test.cpp ${tests}/control/hosmc_test.cpp
  ${tests}/control/differentiator_test.cpp ${tests}/control/window_max_test.cpp
  # The closed-form design (Eigen and binary128 only) supplies the norm tests' ill-conditioned P.
  ${PROJECT_SOURCE_DIR}/src/design/homogeneous_design.cpp)
target_link_libraries(dhosmc_core_tests PRIVATE dhosmc_core GTest::gtest_main)
target_compile_options(dhosmc_core_tests PRIVATE -ffp-contract=off)
# Under an emulator, discovery would run every binary at configure time: list the tests at run.
gtest_discover_tests(dhosmc_core_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                     PROPERTIES TIMEOUT 1200)
