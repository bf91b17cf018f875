find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per engine module; `LABELS` separate fast unit tests from slow physics.
function(edmd_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES" ${ARGN})
  add_executable(${name} ${name}.cpp ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE edmd::edmd GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE
    EDMD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    EDMD_BINARY="$<TARGET_FILE:edmd>")
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT} DISCOVERY_TIMEOUT 60)
  add_dependencies(${name} edmd)
endfunction()

edmd_add_test(theory_test)
edmd_add_test(h5md_test)
edmd_add_test(reference_engine_test LABEL reference)
edmd_add_test(geometry_test)
edmd_add_test(spatial_order_test)
edmd_add_test(event_calendar_test)
edmd_add_test(neighbour_list_test)
edmd_add_test(simulation_test LABEL physics TIMEOUT 900)
edmd_add_test(cli_test)
edmd_add_test(observers_test)
edmd_add_test(observers_physics_test LABEL physics TIMEOUT 900)
edmd_add_test(export_test)
edmd_add_test(fuzz_regression_test)
edmd_add_test(statistics_test)
edmd_add_test(checkpoint_test)

# Checkpoint/restart through the CLI with real signals: kill -9 at random moments and resume
# (bit-identical), SIGTERM, corrupt/foreign checkpoints, a checkpoint that cannot be written,
# determinism across concurrent jobs. Needs h5diff (hdf5-tools).
add_test(NAME checkpoint_restart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_restart_test.sh $<TARGET_FILE:edmd>)
set_tests_properties(checkpoint_restart PROPERTIES LABELS reliability TIMEOUT 600)

# The kernels, lists and engine tests, and the observers' unit tests, again on the x86-64-v4 and
# x86-64-v3 builds of the library (their AVX2 pair kernels and record gathers,
# include/edmd/pair_kernel.hpp, src/simulation.cpp; v4's AVX-512 grid query and range test; the
# AVX2 slot compares and sweep of `cn`, src/observers/cn.cpp): one ctest each, skipped where the
# CPU lacks the level (the executable would not start there).
if(EDMD_ISA_VARIANT)
  foreach(level v4 v3)
    foreach(base neighbour_list_test observers_test)
      set(name ${base}_${level})
      add_executable(${name} ${base}.cpp)
      target_link_libraries(${name} PRIVATE edmd_lib_${level} GTest::gtest_main)
      target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
      target_compile_definitions(${name} PRIVATE
        EDMD_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data" EDMD_BINARY="$<TARGET_FILE:edmd>")
      add_test(NAME ${name}
               COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_if_isa.sh x86-64-${level} $<TARGET_FILE:edmd>
                       $<TARGET_FILE:${name}>)
      set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 300 SKIP_RETURN_CODE 77)
    endforeach()
  endforeach()
endif()

# The version in the binary and its files is the source tree's (refreshed at every build).
add_test(NAME version_stamp COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/version_stamp_test.sh $<TARGET_FILE:edmd> ${PROJECT_SOURCE_DIR})
set_tests_properties(version_stamp PROPERTIES LABELS reliability TIMEOUT 120 SKIP_RETURN_CODE 77)

# The x86-64-v4 and x86-64-v3 builds of the engine give the baseline's bits (no fused multiply-adds; the same
# runs, the same files) and `edmd` runs it where the CPU can. Needs objdump, h5diff, h5dump.
if(EDMD_ISA_VARIANT)
  add_test(NAME isa_variant COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/isa_variant_test.sh
           $<TARGET_FILE:edmd> $<TARGET_FILE:edmd-x86-64-v4> $<TARGET_FILE:edmd-x86-64-v3>)
  set_tests_properties(isa_variant PROPERTIES LABELS reliability TIMEOUT 300 SKIP_RETURN_CODE 77)
endif()
