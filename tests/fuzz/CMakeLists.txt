# libFuzzer targets (clang; configure with -DDHOSMC_BUILD_FUZZERS=ON and
# -DDHOSMC_SANITIZE=address,undefined,fuzzer-no-link). scripts/fuzz.sh runs them.
foreach(target norm expression scenario design)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dhosmc)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# The C API (dhosmc.h): C library and the header-only kernel only.
add_executable(fuzz_c_api fuzz_c_api.cpp)
target_link_libraries(fuzz_c_api PRIVATE dhosmc_c)
target_link_options(fuzz_c_api PRIVATE -fsanitize=fuzzer)
