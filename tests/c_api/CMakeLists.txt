# A C99 program that uses the C API (dhosmc.h): it and the library's source compiled with the
# strictest flags of issue 16 (gcc -std=c99 -Wall -Wextra -Werror -pedantic), run by CTest.
add_executable(dhosmc_c99_program c99_program.c ${PROJECT_SOURCE_DIR}/src/c_api/dhosmc.c)
target_include_directories(dhosmc_c99_program PRIVATE ${PROJECT_SOURCE_DIR}/include)
set_target_properties(dhosmc_c99_program PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                    C_EXTENSIONS OFF)
target_compile_options(dhosmc_c99_program PRIVATE -std=c99 -Wall -Wextra -Werror -pedantic
                                                  -ffp-contract=off -fno-strict-aliasing)
if(UNIX)
  target_link_libraries(dhosmc_c99_program PRIVATE m)
endif()
add_test(NAME c_api.c99_program COMMAND dhosmc_c99_program)

# The installed C API: find_package(dhosmc) → dhosmc::c from a C-only project, and a plain cc
# line against the installed header and libdhosmc_c.a (not in a sanitizer build, whose library
# only links with the sanitizer runtime).
if(NOT DHOSMC_SANITIZE)
  add_test(NAME c_api.package
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/test_c_package.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(c_api.package PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()
