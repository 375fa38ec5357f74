find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Unit and physics tests: one executable, one test file per component or concern.
file(GLOB AGGFLOW_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(aggflow_tests main.cpp ${AGGFLOW_TEST_SOURCES})
target_link_libraries(aggflow_tests PRIVATE aggflow Catch2::Catch2 OpenMP::OpenMP_CXX ${HDF5_C_LIBRARIES}
                                    SUNDIALS::nvecserial_shared)  # test_serial_vector.cpp
target_include_directories(aggflow_tests PRIVATE ${CMAKE_SOURCE_DIR} ${HDF5_C_INCLUDE_DIRS})
target_compile_options(aggflow_tests PRIVATE ${AGGFLOW_WARNINGS})
aggflow_precompile(aggflow_tests <catch2/catch.hpp>)
if(AGGFLOW_SANITIZE)
  target_compile_definitions(aggflow_tests PRIVATE AGGFLOW_SANITIZED=1)  # tests/shell.hpp, kSanitized
  # The test code itself at -O1 (a third less compile time; what the tests spend runs in the kernel).
  target_compile_options(aggflow_tests PRIVATE -O1)
  # Lattice kernels instantiated here too (see AGGFLOW_SANITIZE_O1 in the top-level CMakeLists.txt).
  set_source_files_properties(test_lbm_registry.cpp plugins/lbm_collision_plugin.cpp PROPERTIES
                              COMPILE_OPTIONS "${AGGFLOW_SANITIZE_O1}" SKIP_PRECOMPILE_HEADERS ON)
endif()
# main.cpp defines CATCH_CONFIG_MAIN before it includes Catch (the test runner's implementation).
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
target_compile_definitions(aggflow_tests PRIVATE
  AGGFLOW_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  AGGFLOW_BINARY_DIR="${CMAKE_BINARY_DIR}"
  AGGFLOW_CLI="$<TARGET_FILE:aggflow_cli>")
add_dependencies(aggflow_tests aggflow_cli)
# CTest's discovery splits a test name at ';' (a CMake list) into names that match no test and
# pass without running anything: refuse such names here (nine tests ran nothing that way).
file(GLOB _aggflow_test_sources "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(_f IN LISTS _aggflow_test_sources)
  file(STRINGS "${_f}" _semicolon_names REGEX "TEST_CASE\\(\"[^\"]*;")
  if(_semicolon_names)
    message(FATAL_ERROR "${_f}: a TEST_CASE name holds ';', which CTest's discovery splits into names "
                        "that run nothing; write ',' instead")
  endif()
endforeach()
# Tests tagged [.long] are hidden from the default run (ctest -L long runs them, see docs/testing.md).
catch_discover_tests(aggflow_tests TEST_PREFIX "unit:" PROPERTIES LABELS unit)
# SIGTERM to mpirun with two ranks (tests/test_lbm_mpi.cpp, hidden from the discovery above): alone,
# since mpirun kills ranks that are slow to end after the signal, as they were beside other tests.
add_test(NAME "unit:lbm_ibm under mpirun: a run stopped on 2 ranks resumes (alone)" COMMAND aggflow_tests "[mpi-serial]")
set_tests_properties("unit:lbm_ibm under mpirun: a run stopped on 2 ranks resumes (alone)" PROPERTIES LABELS unit RUN_SERIAL TRUE)
# The long kill campaign (tests/test_kill_trials.cpp, hidden from the discovery above): 100 trials.
add_test(NAME kill:trials_long COMMAND aggflow_tests "[kill-long]")
set_tests_properties(kill:trials_long PROPERTIES LABELS long TIMEOUT 3600)
# The long overdamped runs (hidden from the discovery above): runs of hundreds of revolutions.
add_test(NAME "long:overdamped runs of hundreds of revolutions" COMMAND aggflow_tests "[overdamped][.long]")
set_tests_properties("long:overdamped runs of hundreds of revolutions" PROPERTIES LABELS long TIMEOUT 1200)

# The kernel alone: a program linked against aggflow::core only, its components registered by hand.
add_executable(kernel_alone kernel_alone.cpp)
target_link_libraries(kernel_alone PRIVATE aggflow::core)
target_compile_options(kernel_alone PRIVATE ${AGGFLOW_WARNINGS})
add_test(NAME "kernel:alone: a program on aggflow::core without modules runs a simulation" COMMAND kernel_alone
         ${CMAKE_BINARY_DIR}/test-out/kernel-alone)
set_tests_properties("kernel:alone: a program on aggflow::core without modules runs a simulation" PROPERTIES LABELS unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake)
endif()

# Plugins for the loader tests, built as the example plugin is (MODULE libraries on the kernel).
include(${CMAKE_SOURCE_DIR}/cmake/aggflow_plugin.cmake)
set(AGGFLOW_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/plugins)
foreach(p good wrong_abi wrong_build duplicate no_descriptor no_register lbm_collision history_no_form)
  add_library(test_${p}_plugin MODULE plugins/${p}_plugin.cpp)
  target_link_libraries(test_${p}_plugin PRIVATE aggflow)
  target_include_directories(test_${p}_plugin PRIVATE ${CMAKE_SOURCE_DIR})
  set_target_properties(test_${p}_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${AGGFLOW_TEST_PLUGIN_DIR})
  add_dependencies(aggflow_tests test_${p}_plugin)
endforeach()
# A plugin that adds a lattice-Boltzmann collision operator compiles its kernels: with OpenMP, as the kernel's.
target_link_libraries(test_lbm_collision_plugin PRIVATE OpenMP::OpenMP_CXX)
target_compile_definitions(aggflow_tests PRIVATE AGGFLOW_TEST_PLUGIN_DIR="${AGGFLOW_TEST_PLUGIN_DIR}")

# The example plugin built out of tree against the installed package, then used by a config
# without rebuilding aggflow (skipped in the sanitizer build, whose kernel a plain plugin cannot match).
if(NOT AGGFLOW_SANITIZE AND EXISTS ${CMAKE_SOURCE_DIR}/plugins/hamaker_exact/CMakeLists.txt)
  add_test(NAME plugin:build_example
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/build_example_plugin.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_BUILD_TYPE})
  set_tests_properties(plugin:build_example PROPERTIES FIXTURES_SETUP example_plugin LABELS plugin)
  add_test(NAME plugin:run_example
           COMMAND $<TARGET_FILE:aggflow_cli> run ${CMAKE_SOURCE_DIR}/configs/plugin-hamaker-exact.yaml
                   --set run.duration_strain=0.001 --out ${CMAKE_BINARY_DIR}/test-out/plugin-example -q)
  set_tests_properties(plugin:run_example PROPERTIES FIXTURES_REQUIRED example_plugin LABELS plugin
                       ENVIRONMENT "AGGFLOW_PLUGIN_PATH=${CMAKE_BINARY_DIR}/plugin-build")
  # The example law with history (plugins/rolling_spring) on both integrators (tests/test_plugins.cpp).
  add_test(NAME plugin:history_both_integrators COMMAND aggflow_tests "[plugin-history]")
  set_tests_properties(plugin:history_both_integrators PROPERTIES FIXTURES_REQUIRED example_plugin LABELS plugin
                       ENVIRONMENT "AGGFLOW_PLUGIN_PATH=${CMAKE_BINARY_DIR}/plugin-build-rolling_spring" TIMEOUT 1200)
endif()

# The reduced study sweep in full (a few minutes on 2 cores): the study pipeline end to end.
add_test(NAME study:sweep_reduced
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_reduced_sweep.sh $<TARGET_FILE:aggflow_cli> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-out/sweep-reduced)
set_tests_properties(study:sweep_reduced PROPERTIES LABELS study TIMEOUT 1800 RUN_SERIAL TRUE)

# Outputs as the tools users already have read them (docs/outputs.md): a shortened reference run, a
# small lattice run (lbm_ibm: fluid fields, perturbation and trajectory) and a two-case sweep; then
# MDAnalysis, h5py (H5MD and string conventions of every HDF5 file), tools/aggflow_outputs.py and,
# where it is installed, ParaView's pvbatch read them.
set(AGGFLOW_OUTPUTS_DIR ${CMAKE_BINARY_DIR}/test-out/outputs)
set(AGGFLOW_PYTHON /usr/bin/python3)
add_test(NAME outputs:clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${AGGFLOW_OUTPUTS_DIR})  # a sweep would resume
set_tests_properties(outputs:clean PROPERTIES FIXTURES_SETUP outputs_clean LABELS outputs)
add_test(NAME outputs:reference_run
         COMMAND $<TARGET_FILE:aggflow_cli> run ${CMAKE_SOURCE_DIR}/configs/reference.yaml
                 --set run.duration_strain=0.3 --out ${AGGFLOW_OUTPUTS_DIR}/reference -q)
add_test(NAME outputs:lbm_ibm_run
         COMMAND $<TARGET_FILE:aggflow_cli> run ${CMAKE_SOURCE_DIR}/configs/validation/ibm-spin.yaml
                 --set run.duration_s=4.1666666666666665e-06 --set flow.field_interval=2 --set flow.ibm_validation=none
                 --set "outputs=[{type: h5md}]" --out ${AGGFLOW_OUTPUTS_DIR}/lbm_ibm -q)
add_test(NAME outputs:sweep_run
         COMMAND $<TARGET_FILE:aggflow_cli> sweep ${CMAKE_CURRENT_SOURCE_DIR}/data/outputs-sweep.yaml
                 --out ${AGGFLOW_OUTPUTS_DIR}/sweep --no-report -q)
set_tests_properties(outputs:reference_run PROPERTIES FIXTURES_SETUP outputs_reference FIXTURES_REQUIRED outputs_clean LABELS outputs)
set_tests_properties(outputs:lbm_ibm_run PROPERTIES FIXTURES_SETUP outputs_lbm FIXTURES_REQUIRED outputs_clean LABELS outputs)
set_tests_properties(outputs:sweep_run PROPERTIES FIXTURES_SETUP outputs_sweep FIXTURES_REQUIRED outputs_clean LABELS outputs)
add_test(NAME outputs:mdanalysis
         COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/outputs/mdanalysis_trajectory.py ${AGGFLOW_OUTPUTS_DIR}/reference)
set_tests_properties(outputs:mdanalysis PROPERTIES FIXTURES_REQUIRED outputs_reference LABELS outputs)
add_test(NAME outputs:hdf5_conventions
         COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/outputs/hdf5_conventions.py ${AGGFLOW_OUTPUTS_DIR})
set_tests_properties(outputs:hdf5_conventions PROPERTIES FIXTURES_REQUIRED "outputs_reference;outputs_lbm;outputs_sweep"
                     LABELS outputs)
add_test(NAME outputs:python_module
         COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/outputs/outputs_module.py ${AGGFLOW_OUTPUTS_DIR}/reference
                 ${AGGFLOW_OUTPUTS_DIR}/sweep)
set_tests_properties(outputs:python_module PROPERTIES FIXTURES_REQUIRED "outputs_reference;outputs_sweep" LABELS outputs)
add_test(NAME outputs:sweep_archive
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/outputs/sweep_archive.sh $<TARGET_FILE:aggflow_cli> ${CMAKE_SOURCE_DIR}
                 ${AGGFLOW_OUTPUTS_DIR}/sweep ${AGGFLOW_OUTPUTS_DIR}/sweep-archive)
set_tests_properties(outputs:sweep_archive PROPERTIES FIXTURES_REQUIRED outputs_sweep LABELS outputs)
add_test(NAME outputs:paraview
         COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/outputs/paraview_fields.py ${AGGFLOW_OUTPUTS_DIR}/lbm_ibm
                 ${AGGFLOW_OUTPUTS_DIR}/paraview-slice.png)
set_tests_properties(outputs:paraview PROPERTIES FIXTURES_REQUIRED outputs_lbm LABELS outputs SKIP_RETURN_CODE 77)

# The manual and the results hold together (docs/testing.md, "Docs"): no work-log markers in docs,
# studies and code; every Markdown link resolves and every data file under docs/ and studies/ is
# named by a page; each generated results page regenerates byte for byte. The two checks are also
# run on a tree with a planted defect, where they must fail.
add_test(NAME docs:worklog_markers COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_worklog_markers.py ${CMAKE_SOURCE_DIR})
add_test(NAME docs:layout COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_layout.py ${CMAKE_SOURCE_DIR})
add_test(NAME docs:checks_fail_on_planted_defects
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_planted.sh ${AGGFLOW_PYTHON} ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/test-out/docs-planted)
set_tests_properties(docs:worklog_markers docs:layout docs:checks_fail_on_planted_defects PROPERTIES LABELS docs)
# The tutorial as a new user follows it (docs/tutorial.md), every shell block with short runs; it
# installs the kernel into a scratch prefix and builds its plugin there.
add_test(NAME docs:tutorial
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_tutorial.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/test-out/tutorial)
set_tests_properties(docs:tutorial PROPERTIES LABELS docs TIMEOUT 900)
# The breakage-kernel estimators, fits, daughter distribution and population balance (tools/breakage,
# docs/breakage-kernel.md): synthetic data with known answers, about a minute on one core.
add_test(NAME python:breakage COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/breakage/test_breakage.py)
set_tests_properties(python:breakage PROPERTIES LABELS python TIMEOUT 900)
add_test(NAME python:rpy_fts_shielding COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rpy_fts/test_rpy_fts_shielding.py)
set_tests_properties(python:rpy_fts_shielding PROPERTIES LABELS python TIMEOUT 300)
add_test(NAME python:ibm_ownership COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slab_model/test_ibm_ownership.py)
set_tests_properties(python:ibm_ownership PROPERTIES LABELS python TIMEOUT 120)
add_test(NAME python:coupling_table COMMAND ${AGGFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupling_table/test_coupling_table.py)
set_tests_properties(python:coupling_table PROPERTIES LABELS python TIMEOUT 120)
