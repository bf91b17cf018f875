# Whole-run benchmark: collisions/s, events per collision by type, memory, N scaling.
add_executable(edmd_bench edmd_bench.cpp)
target_link_libraries(edmd_bench PRIVATE edmd::edmd fmt::fmt)
# The start configurations are the tests' (tests/test_configs.hpp).
target_include_directories(edmd_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)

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
