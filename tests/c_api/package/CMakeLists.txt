# A C-only consumer of the installed package: find_package(dhosmc) and dhosmc::c.
cmake_minimum_required(VERSION 3.25)
project(dhosmc_c_consumer LANGUAGES C)
find_package(dhosmc REQUIRED)
add_executable(c_consumer main.c)
target_link_libraries(c_consumer PRIVATE dhosmc::c)
set_target_properties(c_consumer PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
