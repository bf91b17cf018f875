# The engine library (all physics, I/O and theory) and the `edmd` command line.
configure_file(src/version.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/version.cpp @ONLY)

add_library(edmd_lib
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
add_library(edmd::edmd ALIAS edmd_lib)
set_target_properties(edmd_lib PROPERTIES OUTPUT_NAME edmd)
target_compile_features(edmd_lib PUBLIC cxx_std_20)
target_include_directories(edmd_lib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_include_directories(edmd_lib PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(edmd_lib PUBLIC Eigen3::Eigen PRIVATE hdf5::hdf5 fmt::fmt)
target_compile_definitions(edmd_lib PRIVATE ${HDF5_DEFINITIONS})
target_compile_options(edmd_lib PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>)

add_executable(edmd
  app/main.cpp
)
target_link_libraries(edmd PRIVATE edmd::edmd CLI11::CLI11 fmt::fmt)
target_compile_options(edmd PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)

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
install(DIRECTORY include/edmd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT edmdTargets NAMESPACE edmd:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
configure_package_config_file(edmdConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/edmdConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/edmdConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/edmdConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/edmdConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/edmd)
