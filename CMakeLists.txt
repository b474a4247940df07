cmake_minimum_required(VERSION 3.25)
project(dhosmc VERSION 0.1.0 DESCRIPTION "Delayed higher-order sliding mode control" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})  # every program lands in build/
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# The front-ends, tests and installation are on when dhosmc is the top-level project, off when a
# project adds it with add_subdirectory (it then gets the libraries dhosmc::core … dhosmc::io).
option(DHOSMC_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(DHOSMC_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DHOSMC_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ${PROJECT_IS_TOP_LEVEL})
option(DHOSMC_BUILD_MEX "Build the Octave/MATLAB MEX gateway (mkoctfile --mex)" ${PROJECT_IS_TOP_LEVEL})
option(DHOSMC_BUILD_CLI "Build the command-line tool (dhosmc)" ${PROJECT_IS_TOP_LEVEL})
option(DHOSMC_INSTALL "Install rules (headers, libraries, CMake package, pkg-config)" ${PROJECT_IS_TOP_LEVEL})
list(PREPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
set(DHOSMC_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
if(DHOSMC_SANITIZE)
  add_compile_options(-fsanitize=${DHOSMC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${DHOSMC_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# The library, one target per layer (dhosmc::<layer>); arrows point one way:
#   io → analysis → sim → core (model, control);  analysis → design → core, and design feeds
#   control plain data.
# dhosmc::core needs Eigen alone (a controller links nothing else); dhosmc::dhosmc is all of it.
# No contraction into fused multiply-adds anywhere: the same bits on every target (x86-64 has no
# FMA by default, aarch64 would fuse), and a vector lane of the norm's batch stays the scalar solve.
function(dhosmc_layer layer)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${ARGN})
  add_library(dhosmc_${layer} ${sources})
  add_library(dhosmc::${layer} ALIAS dhosmc_${layer})
  target_include_directories(dhosmc_${layer} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  # Position-independent: the Python module and the MEX gateway link it into shared objects.
  set_target_properties(dhosmc_${layer} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${layer})
  # errno is never read after a math call: lets sqrt inline and log/exp be common subexpressions.
  target_compile_options(dhosmc_${layer} PRIVATE -Wall -Wextra -fno-math-errno -ffp-contract=off)
endfunction()
dhosmc_layer(core src/input.cpp src/error.cpp src/model/*.cpp src/control/*.cpp)
target_link_libraries(dhosmc_core PUBLIC Eigen3::Eigen)
# The fixed-size core (include/dhosmc/fixed, header-only) is compiled in its users' translation
# units: they get the no-fusion rule too, so that it performs the IEEE operations of the C API
# and of generated C (compiled -std=c99, which does not fuse) on every target.
target_compile_options(dhosmc_core INTERFACE -ffp-contract=off)
set(DHOSMC_LAYERS dhosmc_core)

# The C API (include/dhosmc.h, C99): kernel.h for double and for float behind caller storage and
# status codes; C only (no C++ runtime, no Eigen), for C, Rust FFI or a Simulink S-function.
add_library(dhosmc_c STATIC src/c_api/dhosmc.c)
add_library(dhosmc::c ALIAS dhosmc_c)
target_include_directories(dhosmc_c PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
set_target_properties(dhosmc_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                                          POSITION_INDEPENDENT_CODE ON EXPORT_NAME c)
# The flags of the C++ layers (the same bits as dhosmc::fixed); the storage is the caller's memory
# seen through the header struct, so no type-based alias analysis.
target_compile_options(dhosmc_c PRIVATE -Wall -Wextra -pedantic -fno-math-errno -ffp-contract=off
                                        -fno-strict-aliasing)
if(UNIX)
  target_link_libraries(dhosmc_c PRIVATE m)
endif()
list(APPEND DHOSMC_LAYERS dhosmc_c)

# DHOSMC_CORE_ONLY: dhosmc::core and its tests alone, with Eigen and GoogleTest only — the
# configuration of a cross build for a controller board (scripts/cross_check.sh).
option(DHOSMC_CORE_ONLY "Build only dhosmc::core (model + control) and its tests" OFF)
# DHOSMC_NO_EXCEPTIONS (with DHOSMC_CORE_ONLY): the core and its users compiled with
# -fno-exceptions; a refused parameter goes to the error handler, then abort (docs/embedded.md).
option(DHOSMC_NO_EXCEPTIONS "Build dhosmc::core with -fno-exceptions (needs DHOSMC_CORE_ONLY)" OFF)
if(DHOSMC_NO_EXCEPTIONS AND NOT DHOSMC_CORE_ONLY)
  message(FATAL_ERROR "DHOSMC_NO_EXCEPTIONS needs DHOSMC_CORE_ONLY=ON: only dhosmc::core is "
                      "written to work without exceptions")
endif()
if(DHOSMC_CORE_ONLY)
  if(DHOSMC_NO_EXCEPTIONS)
    target_compile_options(dhosmc_core PUBLIC -fno-exceptions)
  endif()
  if(DHOSMC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests/core)
  endif()
  return()
endif()

find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(muparser REQUIRED)
find_package(CLI11 REQUIRED)
find_package(LAPACK REQUIRED)
find_package(CSDP REQUIRED)  # cmake/FindCSDP.cmake: CSDP::CSDP
find_package(SLICOT REQUIRED)  # cmake/FindSLICOT.cmake: SLICOT::SLICOT
find_package(NLopt 2.7 CONFIG REQUIRED)  # NLopt::nlopt (+ the header-only nlopt.hpp of libnlopt-cxx-dev): `dhosmc tune`
find_package(Boost 1.74 CONFIG REQUIRED)  # Boost::headers (Boost.Interval): the numeric certificate

dhosmc_layer(sim src/sim/*.cpp)
target_link_libraries(dhosmc_sim PUBLIC dhosmc_core PRIVATE muparser::muparser)
dhosmc_layer(design src/design/*.cpp)
target_link_libraries(dhosmc_design PUBLIC dhosmc_core PRIVATE CSDP::CSDP SLICOT::SLICOT LAPACK::LAPACK Boost::headers NLopt::nlopt m)
target_compile_definitions(dhosmc_design PRIVATE NOSHORTS)  # CSDP's headers
dhosmc_layer(analysis src/analysis/*.cpp)
target_link_libraries(dhosmc_analysis PUBLIC dhosmc_sim dhosmc_design PRIVATE NLopt::nlopt)
dhosmc_layer(io src/io/*.cpp)
target_link_libraries(dhosmc_io PUBLIC dhosmc_analysis dhosmc_design
                                PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# `dhosmc codegen` pastes kernel.h into the C it writes: the text is compiled into dhosmc::io
# (a raw string in a generated .cpp), so the program does not need the source tree at run time.
set(DHOSMC_KERNEL_H ${CMAKE_CURRENT_SOURCE_DIR}/include/dhosmc/fixed/kernel.h)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DHOSMC_KERNEL_H})
file(READ ${DHOSMC_KERNEL_H} DHOSMC_KERNEL_TEXT)
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/generated/kernel_text.cpp CONTENT
  "// Generated by CMake from include/dhosmc/fixed/kernel.h: do not edit.\nnamespace dhosmc::detail {\nextern const char kKernelHText[];\nconst char kKernelHText[] = R\"dhosmc_kernel(@DHOSMC_KERNEL_TEXT@)dhosmc_kernel\";\n}\n" @ONLY)
target_sources(dhosmc_io PRIVATE ${PROJECT_BINARY_DIR}/generated/kernel_text.cpp)
list(APPEND DHOSMC_LAYERS dhosmc_sim dhosmc_design dhosmc_analysis dhosmc_io)
add_library(dhosmc INTERFACE)
add_library(dhosmc::dhosmc ALIAS dhosmc)
target_link_libraries(dhosmc INTERFACE dhosmc_io)

if(DHOSMC_BUILD_TESTS AND NOT DHOSMC_BUILD_CLI)
  message(FATAL_ERROR "DHOSMC_BUILD_TESTS needs DHOSMC_BUILD_CLI=ON: the tests run the CLI")
endif()
if(DHOSMC_BUILD_CLI)
  file(GLOB DHOSMC_APP_SOURCES CONFIGURE_DEPENDS apps/*.cpp)
  add_executable(dhosmc_cli ${DHOSMC_APP_SOURCES})
  set_target_properties(dhosmc_cli PROPERTIES OUTPUT_NAME dhosmc)
  target_link_libraries(dhosmc_cli PRIVATE dhosmc CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_compile_definitions(dhosmc_cli PRIVATE DHOSMC_VERSION="${PROJECT_VERSION}")

  # `dhosmc simulate --format mat` writes MAT-files with libmatio (optional).
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(MATIO QUIET IMPORTED_TARGET matio)
  endif()
  option(DHOSMC_WITH_MATIO "Build simulate --format mat (libmatio)" ${MATIO_FOUND})
  if(DHOSMC_WITH_MATIO)
    pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
    target_link_libraries(dhosmc_cli PRIVATE PkgConfig::MATIO)
    target_compile_definitions(dhosmc_cli PRIVATE DHOSMC_WITH_MATIO=1)
  endif()

  # `dhosmc sweep` under mpirun splits the grid points over the ranks.
  find_package(MPI QUIET COMPONENTS C)
  option(DHOSMC_WITH_MPI "Build dhosmc sweep with MPI" ${MPI_C_FOUND})
  if(DHOSMC_WITH_MPI)
    find_package(MPI REQUIRED COMPONENTS C)
    target_link_libraries(dhosmc_cli PRIVATE MPI::MPI_C)
    target_compile_definitions(dhosmc_cli PRIVATE DHOSMC_WITH_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  endif()
endif()

if(DHOSMC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DHOSMC_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(DHOSMC_BUILD_MEX)
  add_subdirectory(octave)
endif()
if(DHOSMC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
option(DHOSMC_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
if(DHOSMC_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(NOT DHOSMC_INSTALL)
  return()
endif()
# Installation: headers, the layers' libraries, the CLI, a CMake package (find_package(dhosmc) →
# dhosmc::dhosmc and dhosmc::core … dhosmc::io) and a pkg-config file. The Python module and the MEX files install from their
# own directories.
install(TARGETS dhosmc ${DHOSMC_LAYERS} EXPORT dhosmcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
                                            LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(DHOSMC_BUILD_CLI)
  install(TARGETS dhosmc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY include/dhosmc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/dhosmc.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(DHOSMC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dhosmc)
install(EXPORT dhosmcTargets NAMESPACE dhosmc:: DESTINATION ${DHOSMC_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/dhosmcConfig.cmake.in ${PROJECT_BINARY_DIR}/dhosmcConfig.cmake
                              INSTALL_DESTINATION ${DHOSMC_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dhosmcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dhosmcConfig.cmake ${PROJECT_BINARY_DIR}/dhosmcConfigVersion.cmake
              cmake/FindCSDP.cmake cmake/FindSLICOT.cmake DESTINATION ${DHOSMC_CMAKE_DIR})
# The prefix is substituted at install time, so `cmake --install --prefix P` gets a correct file.
install(CODE "set(PROJECT_DESCRIPTION \"${PROJECT_DESCRIPTION}\")
  set(PROJECT_VERSION \"${PROJECT_VERSION}\")
  set(CMAKE_INSTALL_LIBDIR \"${CMAKE_INSTALL_LIBDIR}\")
  set(CMAKE_INSTALL_INCLUDEDIR \"${CMAKE_INSTALL_INCLUDEDIR}\")
  configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/cmake/dhosmc.pc.in\"
                 \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/pkgconfig/dhosmc.pc\" @ONLY)")
