# A tiny consumer of dhosmc (tests/package/test_package.sh): of the installed package
# (find_package), or of the source tree (-DDHOSMC_SOURCE_DIR=…: add_subdirectory, which builds the
# libraries alone — no tests, front-ends or install rules of dhosmc's).
cmake_minimum_required(VERSION 3.25)
project(dhosmc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
if(DHOSMC_SOURCE_DIR)
  add_subdirectory(${DHOSMC_SOURCE_DIR} dhosmc)
else()
  find_package(dhosmc 0.1 REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dhosmc::dhosmc)
# dhosmc::core alone: nothing but Eigen may be needed to link it.
add_executable(core_consumer core_main.cpp)
target_link_libraries(core_consumer PRIVATE dhosmc::core)
