cmake_minimum_required(VERSION 3.20)
project(mrfluid
  VERSION 0.1.0
  DESCRIPTION "Header-only C++20 particle simulation of magnetorheological fluids"
  LANGUAGES CXX)

# Tests, examples and benchmarks only when mrfluid is the top-level project, never in a parent's
# build unless it asks.
option(MRFLUID_BUILD_TESTS "Build mrfluid's tests" ${PROJECT_IS_TOP_LEVEL})
option(MRFLUID_BUILD_EXAMPLES "Build mrfluid's examples" ${PROJECT_IS_TOP_LEVEL})
option(MRFLUID_BUILD_BENCHMARKS "Build mrfluid's benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(MRFLUID_INSTALL "Generate mrfluid's install rules" ${PROJECT_IS_TOP_LEVEL})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Before the target: its install interface names CMAKE_INSTALL_INCLUDEDIR, which must be set on
# the first configure already.
include(GNUInstallDirs)

# ---- the library: one INTERFACE target, C++20, bringing Eigen ----------------------------------
add_library(mrfluid INTERFACE)
add_library(mrfluid::mrfluid ALIAS mrfluid)
target_compile_features(mrfluid INTERFACE cxx_std_20)
target_link_libraries(mrfluid INTERFACE Eigen3::Eigen)
target_include_directories(mrfluid INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# OpenMP for the parallel force, field and solve loops (core/parallel.hpp; docs/parallel.md). An
# INTERFACE dependency: consumers compile the headers with -fopenmp too (and the installed
# package finds OpenMP again). Without it the same code compiles serially.
find_package(OpenMP COMPONENTS CXX QUIET)
if(OpenMP_CXX_FOUND)
  set(mrfluid_openmp_default ON)
else()
  set(mrfluid_openmp_default OFF)
endif()
option(MRFLUID_USE_OPENMP "Run mrfluid's loops on OpenMP threads" ${mrfluid_openmp_default})
if(MRFLUID_USE_OPENMP)
  if(NOT OpenMP_CXX_FOUND)
    message(FATAL_ERROR "MRFLUID_USE_OPENMP is ON but OpenMP for C++ was not found")
  endif()
  target_link_libraries(mrfluid INTERFACE OpenMP::OpenMP_CXX)
endif()
message(STATUS "mrfluid: OpenMP ${MRFLUID_USE_OPENMP}")

if(MRFLUID_INSTALL)
  include(cmake/install.cmake)
endif()

# ---- the project's own builds ------------------------------------------------------------------
if(MRFLUID_BUILD_TESTS OR MRFLUID_BUILD_EXAMPLES OR MRFLUID_BUILD_BENCHMARKS)
  include(cmake/warnings.cmake)  # mrfluid_warnings: for our own targets only, never exported
endif()
if(MRFLUID_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MRFLUID_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MRFLUID_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
