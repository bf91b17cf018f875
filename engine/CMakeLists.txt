# The engine library (all physics, I/O and theory) and the `edmd` command line.
# version.cpp: written at configure time (so that it exists for tools reading the compile
# database) and refreshed at every build by the edmd_version target (cmake/edmd_git_version.cmake).
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)
add_custom_target(edmd_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
          -DIN=${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp.in -DOUT=${CMAKE_CURRENT_BINARY_DIR}/version.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/edmd_git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  COMMENT "git version of the source tree"
  VERBATIM)

set(EDMD_LIB_SOURCES
  ${CMAKE_CURRENT_BINARY_DIR}/version.cpp
  src/theory.cpp
  src/theory_table.cpp
  src/h5md_writer.cpp
  src/h5md_reader.cpp
  src/lees_edwards.cpp
  src/cell_list.cpp
  src/event_calendar.cpp
  src/neighbour_list.cpp
  src/simulation.cpp
  src/spatial_order.cpp
  src/statistics.cpp
  src/checkpoint.cpp
  src/prepare.cpp
  src/run.cpp
  src/observers/scalars.cpp
  src/observers/registry.cpp
  src/observers/common.cpp
  src/observers/tcoll.cpp
  src/observers/cn.cpp
  src/observers/rdf.cpp
  src/observers/corr.cpp
  src/observers/profile.cpp
  src/export.cpp
)

# The engine library, built once for the x86-64 baseline (any x86-64 CPU) and, optionally, again
# for a newer instruction-set level (`isa` empty: the baseline). -ffp-contract=off: no fused
# multiply-adds, so every build performs the same IEEE operations and gives the same bits (a
# run is fixed by its parameters and seed, on any CPU).
function(edmd_engine_library name isa)
  add_library(${name} ${EDMD_LIB_SOURCES})
  add_dependencies(${name} edmd_version)
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>)
  target_include_directories(${name} PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen PRIVATE hdf5::hdf5 fmt::fmt)
  target_compile_definitions(${name} PRIVATE ${HDF5_DEFINITIONS} EDMD_ISA_NAME="$<IF:$<BOOL:${isa}>,${isa},x86-64>")
  target_compile_options(${name} PRIVATE
    $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)
  # PUBLIC: whatever links the engine (the CLI, tests, benchmarks) compiles its inline code alike.
  target_compile_options(${name} PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
  if(isa STREQUAL "x86-64-v4")
    target_compile_options(${name} PUBLIC ${EDMD_V4_FLAGS})
  elseif(isa)
    target_compile_options(${name} PUBLIC -march=${isa})
  endif()
endfunction()

edmd_engine_library(edmd_lib "")
add_library(edmd::edmd ALIAS edmd_lib)
set_target_properties(edmd_lib PROPERTIES OUTPUT_NAME edmd)

# The x86-64-v4 build (AVX-512; PREFETCHW, which every AVX-512 CPU has) and the x86-64-v3 build
# (AVX2, FMA, BMI: most CPUs without AVX-512): `edmd` runs the best of them that the CPU supports
# in its place (include/edmd/isa_dispatch.hpp); on the benchmark machine v4 is 22-33% and v3
# 17-24% faster per collision than the baseline (benchmarks/LOG.md, session 17), with the same
# results bit for bit (tests/isa_variant_test.sh).
include(CheckCXXCompilerFlag)
set(EDMD_V4_FLAGS -march=x86-64-v4 -mprfchw)
set(EDMD_ISA_POSSIBLE OFF)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  check_cxx_compiler_flag("-march=x86-64-v4 -mprfchw" EDMD_HAVE_V4_FLAG)
  check_cxx_compiler_flag("-march=x86-64-v3" EDMD_HAVE_V3_FLAG)
  if(EDMD_HAVE_V4_FLAG AND EDMD_HAVE_V3_FLAG)
    set(EDMD_ISA_POSSIBLE ON)
  endif()
endif()
option(EDMD_ISA_VARIANT "also build edmd for x86-64-v4 (AVX-512) and x86-64-v3 (AVX2), run in its place on CPUs that have them" ${EDMD_ISA_POSSIBLE})
if(EDMD_ISA_VARIANT AND NOT EDMD_ISA_POSSIBLE)
  message(FATAL_ERROR "EDMD_ISA_VARIANT needs an x86-64 GCC or Clang that accepts -march=x86-64-v4 and -march=x86-64-v3")
endif()
if(EDMD_ISA_VARIANT)
  edmd_engine_library(edmd_lib_v4 "x86-64-v4")
  set_target_properties(edmd_lib_v4 PROPERTIES OUTPUT_NAME edmd-x86-64-v4)
  edmd_engine_library(edmd_lib_v3 "x86-64-v3")
  set_target_properties(edmd_lib_v3 PROPERTIES OUTPUT_NAME edmd-x86-64-v3)
endif()
# The command line on one build of the library.
function(edmd_cli name lib)
  add_executable(${name} app/main.cpp)
  target_link_libraries(${name} PRIVATE ${lib} CLI11::CLI11 fmt::fmt)
  target_compile_options(${name} PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
endfunction()

edmd_cli(edmd edmd::edmd)
if(EDMD_ISA_VARIANT)
  edmd_cli(edmd-x86-64-v4 edmd_lib_v4)
  edmd_cli(edmd-x86-64-v3 edmd_lib_v3)
  target_compile_definitions(edmd PRIVATE EDMD_DISPATCH_V4="edmd-x86-64-v4" EDMD_DISPATCH_V3="edmd-x86-64-v3")
  add_dependencies(edmd edmd-x86-64-v4 edmd-x86-64-v3)  # building edmd builds what it runs in its place
endif()

# Installation: library, headers, CLI and a CMake package, so that another project can
#   find_package(edmd REQUIRED)   target_link_libraries(x PRIVATE edmd::edmd)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(edmd_lib PROPERTIES EXPORT_NAME edmd)
set_target_properties(edmd PROPERTIES EXPORT_NAME cli)  # edmd::cli, the command line
install(TARGETS edmd_lib edmd EXPORT edmdTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(EDMD_ISA_VARIANT)
  install(TARGETS edmd-x86-64-v4 edmd-x86-64-v3 RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})  # next to edmd: found there
endif()
install(DIRECTORY include/edmd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT edmdTargets NAMESPACE edmd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
configure_package_config_file(edmdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/edmdConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/edmdConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/edmdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/edmdConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
