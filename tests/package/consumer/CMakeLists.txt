# A tiny consumer of the installed dhosmc package (tests/package/test_package.sh).
cmake_minimum_required(VERSION 3.25)
project(dhosmc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dhosmc 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE dhosmc::dhosmc)
# dhosmc::core alone: nothing but Eigen may be needed to link it.
add_executable(core_consumer core_main.cpp)
target_link_libraries(core_consumer PRIVATE dhosmc::core)
