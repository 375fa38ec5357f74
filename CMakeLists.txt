cmake_minimum_required(VERSION 3.20)
project(aggflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AGGFLOW_WERROR "Treat warnings as errors" OFF)
option(AGGFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AGGFLOW_BUILD_TESTS "Build the Catch2 test suite" ON)
option(AGGFLOW_FUZZ "Build only the kernel and the libFuzzer harnesses of tests/fuzz/ (clang; tools/fuzz.sh)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# SUNDIALS 6.4 (Debian libsundials-dev): CVODE for the inertia-free implicit integrator.
find_package(SUNDIALS 6 REQUIRED)

# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105651).
set(AGGFLOW_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND AGGFLOW_WARNINGS -Wno-restrict)
endif()
if(AGGFLOW_WERROR)
  list(APPEND AGGFLOW_WARNINGS -Werror)
endif()
if(AGGFLOW_SANITIZE)
  # The sanitizers' instrumentation makes GCC 12 report false maybe-uninitialized warnings on
  # std::variant (the plain build keeps the warning as an error).
  list(APPEND AGGFLOW_WARNINGS -Wno-maybe-uninitialized)
  # -g1: line tables are all a sanitizer report needs (full debug info costs a third of the compile
  # time). Later options win, so this overrides the -g of CMAKE_CXX_FLAGS_RELWITHDEBINFO.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g1)
  add_link_options(-fsanitize=address,undefined)
  # The files that instantiate the lattice kernels (AGGFLOW_SANITIZE_O1, also in tests/) at -O1: at
  # -O2, GCC 12 spent 15 min of CI's 90 on the instrumented kernels of lattice_registry.cpp alone
  # (65 s at -O1). The library stays at -O2: with it at -O1 the tests ran twice as slowly.
  set(AGGFLOW_SANITIZE_O1 "-O1")
  # Without the precompiled header: GCC built with one at -O2 spent 800 s on the file at -O1 too.
  set_source_files_properties(modules/flow/lbm/lattice_registry.cpp PROPERTIES COMPILE_OPTIONS "${AGGFLOW_SANITIZE_O1}"
                              SKIP_PRECOMPILE_HEADERS ON)
endif()
if(AGGFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AGGFLOW_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++, as tools/fuzz.sh does")
  endif()
  # Coverage for libFuzzer everywhere, ASan + UBSan (every UB report fatal); the harnesses link the driver.
  # -O1 with line tables, as libFuzzer's documentation builds harnesses (and as the sanitizer build).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
                      -O1 -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
  # clang 14 ignores GCC's prefer-vector-width in target attributes (the LBM kernels' AVX-512 variant):
  # not an error here.
  list(APPEND AGGFLOW_WARNINGS -Wno-ignored-attributes)
  # No harness runs a lattice (fuzz_support.hpp): the lattice sources, whose kernels take minutes to
  # compile instrumented, are built plain (and their `omp simd` loops may stay scalar).
  file(GLOB_RECURSE AGGFLOW_LATTICE_SOURCES CONFIGURE_DEPENDS modules/flow/lbm/*.cpp)
  # Built with other options than the precompiled header's, which clang refuses.
  set_source_files_properties(${AGGFLOW_LATTICE_SOURCES} PROPERTIES COMPILE_OPTIONS "-fno-sanitize=all;-O1;-g0;-Wno-pass-failed"
                              SKIP_PRECOMPILE_HEADERS ON)
endif()

# Build id: what a plugin must match to be loaded (design.md, plugin ABI).
set(AGGFLOW_ABI_VERSION 3)
string(TOLOWER "${CMAKE_BUILD_TYPE}" AGGFLOW_BUILD_TYPE_LC)
set(AGGFLOW_BUILD_ID "gcc-${CMAKE_CXX_COMPILER_VERSION};c++${CMAKE_CXX_STANDARD};eigen-${Eigen3_VERSION};align-${CMAKE_CXX_COMPILER_ID};real-double;${AGGFLOW_BUILD_TYPE_LC}")
configure_file(core/include/aggflow/build_info.hpp.in ${CMAKE_BINARY_DIR}/generated/aggflow/build_info.hpp @ONLY)

# Two libraries: the kernel aggflow::core (core/: particles, pairs, the loop, configuration, plugins;
# it knows no component by name and links without modules/), and aggflow, the built-in components
# (modules/) on top of it. Tools, tests and plugins link aggflow; a program with components of its
# own may link aggflow::core alone (tests/kernel_alone.cpp).
file(GLOB_RECURSE AGGFLOW_CORE_SOURCES CONFIGURE_DEPENDS core/src/*.cpp)
file(GLOB_RECURSE AGGFLOW_MODULE_SOURCES CONFIGURE_DEPENDS modules/*.cpp)
add_library(aggflow_core SHARED ${AGGFLOW_CORE_SOURCES})
add_library(aggflow::core ALIAS aggflow_core)
set_target_properties(aggflow_core PROPERTIES EXPORT_NAME core)
add_library(aggflow SHARED ${AGGFLOW_MODULE_SOURCES})
add_library(aggflow::aggflow ALIAS aggflow)
# The RPY product's vector loop takes one square root per pair; GCC vectorizes it only without errno
# (the loop takes no root of a negative number). Without the precompiled header, which was built
# with errno.
# Instrumented for fuzzing, the loop stays scalar (as the lattice's, above).
set(AGGFLOW_RPY_OPTIONS -fno-math-errno)
if(AGGFLOW_FUZZ)
  list(APPEND AGGFLOW_RPY_OPTIONS -Wno-pass-failed)
endif()
set_source_files_properties(modules/flow/rpy/rpy_tensor.cpp PROPERTIES COMPILE_OPTIONS "${AGGFLOW_RPY_OPTIONS}"
                            SKIP_PRECOMPILE_HEADERS ON)
# Precompiled headers: the third-party headers that nearly every file includes through the kernel's.
# Parsing them was most of a small file's compile time (van_der_waals.cpp, 23 lines: 6 of 10 s), and
# CI builds the whole tree three times. On in the sanitizer and fuzz builds (tools/test.sh --sanitize,
# tools/fuzz.sh); off in the default Release build: there GCC 12 at -O3 reports false overflows
# inside std::string's inlined copies (char_traits.h) once the standard headers come precompiled.
option(AGGFLOW_PCH "Precompile the common third-party headers" OFF)
set(AGGFLOW_PCH_HEADERS <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp> <spdlog/spdlog.h> <algorithm> <filesystem>
    <functional> <map> <memory> <optional> <string> <variant> <vector>)
function(aggflow_precompile target)
  if(AGGFLOW_PCH)
    target_precompile_headers(${target} PRIVATE ${AGGFLOW_PCH_HEADERS} ${ARGN})
  endif()
endfunction()
aggflow_precompile(aggflow_core)
aggflow_precompile(aggflow)
target_include_directories(aggflow_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/core/include>
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:include>)
target_include_directories(aggflow_core PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(aggflow_core PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
                                   PRIVATE OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES} ${CMAKE_DL_LIBS})
target_compile_options(aggflow_core PRIVATE ${AGGFLOW_WARNINGS})
if(NOT AGGFLOW_SANITIZE AND NOT AGGFLOW_FUZZ)
  # Every symbol the kernel uses is its own or its dependencies': a call into modules/ fails to link.
  target_link_options(aggflow_core PRIVATE -Wl,--no-undefined)
endif()
target_include_directories(aggflow PRIVATE ${CMAKE_SOURCE_DIR} ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(aggflow PUBLIC aggflow_core
                              PRIVATE OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                              SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunlinsolspgmr_shared)
target_compile_options(aggflow PRIVATE ${AGGFLOW_WARNINGS})
# MPI (optional): `mpirun -np K aggflow run` splits the lattice over K ranks (aggflow/communicator.hpp,
# docs/lbm.md), `mpirun aggflow sweep` spreads cases (docs/studies.md). MPI_Init is called only when an
# MPI launcher set the environment (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_SIZE), so a plain run never
# pays for it; without MPI everything builds and runs on one rank.
option(AGGFLOW_MPI "Split lattices and spread sweep cases over MPI ranks under mpirun" ON)
if(AGGFLOW_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(aggflow_core PRIVATE MPI::MPI_C)
    set_source_files_properties(core/src/communicator.cpp PROPERTIES COMPILE_DEFINITIONS AGGFLOW_HAVE_MPI=1)
  endif()
endif()
set_target_properties(aggflow_core aggflow PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${AGGFLOW_ABI_VERSION})

if(AGGFLOW_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

file(GLOB AGGFLOW_CLI_SOURCES CONFIGURE_DEPENDS tools/aggflow/*.cpp)
add_executable(aggflow_cli ${AGGFLOW_CLI_SOURCES})
set_target_properties(aggflow_cli PROPERTIES OUTPUT_NAME aggflow)
target_link_libraries(aggflow_cli PRIVATE aggflow CLI11::CLI11 OpenMP::OpenMP_CXX)
target_compile_options(aggflow_cli PRIVATE ${AGGFLOW_WARNINGS})
aggflow_precompile(aggflow_cli)
target_include_directories(aggflow_cli PRIVATE ${CMAKE_SOURCE_DIR})
set_target_properties(aggflow_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
# `aggflow sweep` runs the report scripts of tools/ (overridable with AGGFLOW_TOOLS_DIR at run time).
target_compile_definitions(aggflow_cli PRIVATE AGGFLOW_TOOLS_DIR_DEFAULT="${CMAKE_SOURCE_DIR}/tools")
if(AGGFLOW_MPI AND MPI_C_FOUND)
  target_link_libraries(aggflow_cli PRIVATE MPI::MPI_C)
  target_compile_definitions(aggflow_cli PRIVATE AGGFLOW_HAVE_MPI=1)
endif()

# Install the kernel's public headers and a CMake package so that plugins build out of tree.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS aggflow_core aggflow EXPORT aggflowTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS aggflow_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY core/include/aggflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
# The lattice-Boltzmann headers, for plugins that add a collision operator or boundary (docs/lbm.md).
install(DIRECTORY modules/flow/lbm/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/modules/flow/lbm FILES_MATCHING PATTERN "*.hpp"
        PATTERN ibm EXCLUDE)
install(FILES ${CMAKE_BINARY_DIR}/generated/aggflow/build_info.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/aggflow)
install(EXPORT aggflowTargets NAMESPACE aggflow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aggflow)
configure_package_config_file(cmake/aggflowConfig.cmake.in ${CMAKE_BINARY_DIR}/aggflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aggflow)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/aggflowConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/aggflowConfig.cmake ${CMAKE_BINARY_DIR}/aggflowConfigVersion.cmake
        cmake/aggflow_plugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/aggflow)

if(AGGFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Benchmark harnesses and other tool executables (not in the sanitizer build: no test runs them).
if(NOT AGGFLOW_SANITIZE)
  add_subdirectory(tools)
endif()
