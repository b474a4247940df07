find_package(benchmark REQUIRED)
file(GLOB DHOSMC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dhosmc_bench ${DHOSMC_BENCH_SOURCES})
target_link_libraries(dhosmc_bench PRIVATE dhosmc benchmark::benchmark benchmark::benchmark_main)
