# Project-level checks, registered with ctest (included from tests/CMakeLists.txt):
#   headers_alone_<compiler>   every header under include/ compiles on its own, warning-free
#                              (cmake/check_headers.cmake), with g++ and, when found, clang++
#   consumer_<way>             a user's project (tests/consumer) builds and runs against mrfluid
#                              through find_package, add_subdirectory and FetchContent
#                              (cmake/run_consumer.cmake)

# ---- OpenMP threads in the test executables ---------------------------------------------------
# Under `ctest -j2` on a shared 2-core machine the test programs' OpenMP threads outnumber the
# cores; threads that spin while they wait (libgomp's default) then make every parallel region
# wait for a descheduled thread (measured: test_integrate 8 s with passive waiting, 110 s
# spinning, at a load of 15). Tests therefore wait passively; docs/parallel.md.
if(MRFLUID_USE_OPENMP)
  get_directory_property(mrfluid_unit_tests TESTS)
  foreach(test IN LISTS mrfluid_unit_tests)
    set_property(TEST ${test} APPEND PROPERTY ENVIRONMENT "OMP_WAIT_POLICY=passive")
  endforeach()
endif()

# ---- headers alone -----------------------------------------------------------------------------
get_target_property(mrfluid_eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
if(NOT mrfluid_eigen_includes)
  set(mrfluid_eigen_includes "")
endif()
list(JOIN mrfluid_eigen_includes "|" mrfluid_eigen_includes)

set(mrfluid_header_compilers "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND mrfluid_header_compilers "gcc=${CMAKE_CXX_COMPILER}")
else()
  find_program(MRFLUID_GXX NAMES g++ DOC "g++ for the headers-alone check")
  if(MRFLUID_GXX)
    list(APPEND mrfluid_header_compilers "gcc=${MRFLUID_GXX}")
  endif()
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  list(APPEND mrfluid_header_compilers "clang=${CMAKE_CXX_COMPILER}")
else()
  find_program(MRFLUID_CLANGXX NAMES clang++ clang++-19 clang++-18 clang++-17 clang++-16
                                     clang++-15 clang++-14
               DOC "clang++ for the headers-alone check (optional)")
  if(MRFLUID_CLANGXX)
    list(APPEND mrfluid_header_compilers "clang=${MRFLUID_CLANGXX}")
  endif()
endif()

cmake_host_system_information(RESULT mrfluid_cores QUERY NUMBER_OF_LOGICAL_CORES)
if(NOT mrfluid_cores GREATER 2)
  set(mrfluid_cores 2)
endif()
set(MRFLUID_CHECK_JOBS ${mrfluid_cores} CACHE STRING "Compilers the headers-alone check runs at once")
foreach(entry IN LISTS mrfluid_header_compilers)
  string(REPLACE "=" ";" entry "${entry}")
  list(GET entry 0 name)
  list(GET entry 1 compiler)
  add_test(NAME headers_alone_${name}
    COMMAND ${CMAKE_COMMAND}
      "-DCOMPILER=${compiler}"
      "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/headers_alone/${name}"
      "-DINCLUDE_DIRS=${mrfluid_eigen_includes}"
      "-DJOBS=${MRFLUID_CHECK_JOBS}"
      -P "${PROJECT_SOURCE_DIR}/cmake/check_headers.cmake")
  set_tests_properties(headers_alone_${name} PROPERTIES
    # It keeps MRFLUID_CHECK_JOBS compilers busy: under `ctest -j2` it runs beside nothing else.
    TIMEOUT 900 PROCESSORS 2 LABELS packaging)
endforeach()
if(NOT mrfluid_header_compilers MATCHES "clang=")
  message(STATUS "mrfluid: clang++ not found; headers are checked alone with g++ only")
endif()

# ---- consumer projects -------------------------------------------------------------------------
find_package(Git QUIET)
set(mrfluid_consumer_ways subdirectory fetchcontent)
if(MRFLUID_INSTALL)
  list(PREPEND mrfluid_consumer_ways find_package)
endif()
foreach(way IN LISTS mrfluid_consumer_ways)
  add_test(NAME consumer_${way}
    COMMAND ${CMAKE_COMMAND}
      "-DMODE=${way}"
      "-DSOURCE_DIR=${PROJECT_SOURCE_DIR}"
      "-DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer/${way}"
      "-DINSTALL_FROM=${PROJECT_BINARY_DIR}"
      "-DGENERATOR=${CMAKE_GENERATOR}"
      "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}"
      "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
      "-DEigen3_DIR=${Eigen3_DIR}"
      "-DGIT_EXECUTABLE=${GIT_EXECUTABLE}"
      -P "${PROJECT_SOURCE_DIR}/cmake/run_consumer.cmake")
  set_tests_properties(consumer_${way} PROPERTIES TIMEOUT 900 LABELS packaging)
endforeach()
