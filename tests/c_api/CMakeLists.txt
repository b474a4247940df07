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
