find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests mirror src/: tests/<component>/*_test.cpp.
file(GLOB_RECURSE DHOSMC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER DHOSMC_TEST_SOURCES EXCLUDE REGEX "/alloc/")
add_executable(dhosmc_tests ${DHOSMC_TEST_SOURCES})
target_link_libraries(dhosmc_tests PRIVATE dhosmc dhosmc_c GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(dhosmc_tests PRIVATE
  DHOSMC_CLI="$<TARGET_FILE:dhosmc_cli>"
  DHOSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DHOSMC_VERSION="${PROJECT_VERSION}")
add_dependencies(dhosmc_tests dhosmc_cli)
gtest_discover_tests(dhosmc_tests DISCOVERY_TIMEOUT 60)
# Boost.Interval's default rounding (fesetround per operation), the reference of
# design/interval_test.cpp: -frounding-math, GCC's and clang's, keeps each of its operations
# between the mode switches.
set_source_files_properties(design/interval_boost_default_test.cpp PROPERTIES COMPILE_OPTIONS
                            -frounding-math)
add_subdirectory(c_api)  # the C API from a C99 program

# Hot paths allocate nothing: a separate binary that counts every malloc (it replaces malloc, so
# it cannot run under AddressSanitizer, which does too).
if(NOT DHOSMC_SANITIZE MATCHES "address")
file(GLOB DHOSMC_ALLOC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/alloc/*.cpp)
add_executable(dhosmc_alloc_tests ${DHOSMC_ALLOC_SOURCES})
target_link_libraries(dhosmc_alloc_tests PRIVATE dhosmc GTest::gtest_main)
target_compile_definitions(dhosmc_alloc_tests PRIVATE DHOSMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(dhosmc_alloc_tests DISCOVERY_TIMEOUT 60)
endif()

# The fixed-size core's compile test and full norm search (tests/fixed/CMakeLists.txt).
add_subdirectory(fixed)

# The installed package: find_package(dhosmc) and pkg-config consumers (tests/package/); not in
# a sanitizer build, whose library only links with the sanitizer runtime.
if(NOT DHOSMC_SANITIZE)
add_test(NAME package.consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
set_tests_properties(package.consumer PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# Everything the sources call is installed by scripts/setup.sh (tests/setup/requirements_test.py).
if(Python3_EXECUTABLE)
  set(DHOSMC_TEST_PYTHON ${Python3_EXECUTABLE})
else()
  set(DHOSMC_TEST_PYTHON /usr/bin/python3)
endif()
add_test(NAME setup.requirements
         COMMAND ${DHOSMC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/setup/requirements_test.py
                 ${PROJECT_SOURCE_DIR})

# The include graph points one way, and dhosmc::core includes only std and Eigen.
add_test(NAME setup.layers
         COMMAND ${DHOSMC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/setup/layers_test.py
                 ${PROJECT_SOURCE_DIR})

# An independent check of `design lmi` (orders 2…12): the K, P written satisfy the LMIs of
# Theorem 1 in exact rational arithmetic (Python's fractions; no dhosmc code involved).
add_test(NAME design.lmi_exact_check
         COMMAND ${DHOSMC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/design/lmi_exact_check.py
                 $<TARGET_FILE:dhosmc_cli>)
set_tests_properties(design.lmi_exact_check PROPERTIES TIMEOUT 300)

# The homogeneous norm's full-size randomized accuracy check (scripts/norm_accuracy.sh); the CI
# test HomogeneousNorm.RandomizedAccuracyAgainstLongDouble runs a small one.
add_executable(dhosmc_norm_accuracy model/norm_accuracy.cpp)
target_link_libraries(dhosmc_norm_accuracy PRIVATE dhosmc)

# The generated controller on an emulated Cortex-M4F (tests/deploy/).
add_subdirectory(deploy)
