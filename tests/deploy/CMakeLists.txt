# deploy.cortex_m4 (issue 16): `dhosmc codegen` on the paper's design (tests/deploy/
# paper_design.json: K, P of Section 6), the Section 6 loop and the vectors' replay built for the
# host and for a Cortex-M4F, run under qemu-system-arm -M mps2-an386; fails when the M4 differs
# from the host or the library beyond tolerance or a target (instructions per step, flash, RAM)
# is missed; skipped (77) without gcc-arm-none-eabi, libnewlib-arm-none-eabi or qemu-system-arm.
add_test(NAME deploy.cortex_m4
         COMMAND ${DHOSMC_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/deploy_test.py
                 --cli $<TARGET_FILE:dhosmc_cli>
                 --design ${CMAKE_CURRENT_SOURCE_DIR}/paper_design.json
                 --work ${CMAKE_CURRENT_BINARY_DIR}/cortex_m4)
# Under test.sh's execve trace (strace -f) the QEMU run is slow: measured 73 s against 9 s untraced,
# and it passed 120 s on a loaded machine.
set_tests_properties(deploy.cortex_m4 PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
