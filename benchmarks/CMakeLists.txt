# Whole-run benchmark: collisions/s, events per collision by type, memory, N scaling.
add_executable(edmd_bench edmd_bench.cpp)
target_link_libraries(edmd_bench PRIVATE edmd::edmd fmt::fmt)
# The start configurations are the tests' (tests/test_configs.hpp).
target_include_directories(edmd_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(edmd_bench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
if(EDMD_ISA_VARIANT)
  # The same benchmark on the x86-64-v4 engine; edmd_bench runs it in its place where the CPU can.
  add_executable(edmd_bench-x86-64-v4 edmd_bench.cpp)
  target_link_libraries(edmd_bench-x86-64-v4 PRIVATE edmd_lib_v4 fmt::fmt)
  target_include_directories(edmd_bench-x86-64-v4 PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(edmd_bench-x86-64-v4 PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
  target_compile_definitions(edmd_bench PRIVATE EDMD_DISPATCH_TO="edmd_bench-x86-64-v4")
  add_dependencies(edmd_bench edmd_bench-x86-64-v4)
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
