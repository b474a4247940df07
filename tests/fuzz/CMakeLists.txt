# libFuzzer targets (clang; configure with -DDHOSMC_BUILD_FUZZERS=ON and
# -DDHOSMC_SANITIZE=address,undefined,fuzzer-no-link). scripts/fuzz.sh runs them.
foreach(target norm expression scenario design)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dhosmc)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
