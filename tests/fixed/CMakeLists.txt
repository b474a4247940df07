# The fixed-size core's tests beyond the unit tests (tests/fixed/*_test.cpp are in dhosmc_tests).

# The templates compile with -fno-exceptions -fno-rtti -Wall -Wextra -Werror (a test, so that a
# violation is a failing test, not a broken build).
add_test(NAME fixed.compile_no_exceptions
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fno-exceptions -fno-rtti -Wall -Wextra -Werror
                 -I${PROJECT_SOURCE_DIR}/include -c ${CMAKE_CURRENT_SOURCE_DIR}/no_exceptions_tu.cpp
                 -o ${CMAKE_CURRENT_BINARY_DIR}/no_exceptions_tu.o)

# The full adversarial search of the norm's iteration count (behind kNormWorstIterations; 71 s
# of CPU): not in the default run (a configuration of its own), run by
#   ctest --test-dir build -C fixed_search -L fixed_search --output-on-failure
add_executable(dhosmc_fixed_norm_search norm_search.cpp)
target_link_libraries(dhosmc_fixed_norm_search PRIVATE dhosmc)
add_test(NAME fixed.norm_search CONFIGURATIONS fixed_search
         COMMAND dhosmc_fixed_norm_search 100000)
set_tests_properties(fixed.norm_search PROPERTIES LABELS fixed_search TIMEOUT 1800)
