# Whole-run benchmark: collisions/s, events per collision by type, memory, N scaling; also on the
# x86-64-v4 and x86-64-v3 engines, which edmd_bench runs in its place where the CPU can (as edmd does).
function(edmd_whole_run_bench name lib)
  add_executable(${name} edmd_bench.cpp)
  target_link_libraries(${name} PRIVATE ${lib} fmt::fmt)
  # The start configurations are the tests' (tests/test_configs.hpp).
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endfunction()
edmd_whole_run_bench(edmd_bench edmd::edmd)
if(EDMD_ISA_VARIANT)
  edmd_whole_run_bench(edmd_bench-x86-64-v4 edmd_lib_v4)
  edmd_whole_run_bench(edmd_bench-x86-64-v3 edmd_lib_v3)
  target_compile_definitions(edmd_bench PRIVATE EDMD_DISPATCH_V4="edmd_bench-x86-64-v4"
                                                EDMD_DISPATCH_V3="edmd_bench-x86-64-v3")
  add_dependencies(edmd_bench edmd_bench-x86-64-v4 edmd_bench-x86-64-v3)
endif()

# Event-sequence dump (Debug vs Release, benchmarks/compare_builds.sh) and reference comparison.
add_executable(edmd_events edmd_events.cpp)
target_link_libraries(edmd_events PRIVATE edmd::edmd fmt::fmt)
target_include_directories(edmd_events PRIVATE ${PROJECT_SOURCE_DIR}/tests)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(edmd_micro micro.cpp)
  target_link_libraries(edmd_micro PRIVATE edmd::edmd benchmark::benchmark_main)
  target_include_directories(edmd_micro PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
