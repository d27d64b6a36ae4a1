# Builds and runs tests/consumer (a user's project) against mrfluid brought in one way:
#
#   cmake -DMODE=find_package|subdirectory|fetchcontent -DSOURCE_DIR=<mrfluid source>
#         -DWORK_DIR=<scratch dir, emptied first> [-DINSTALL_FROM=<configured mrfluid build>]
#         [-DGENERATOR=...] [-DMAKE_PROGRAM=...] [-DCXX_COMPILER=...] [-DEigen3_DIR=...]
#         [-DGIT_EXECUTABLE=...] -P run_consumer.cmake
#
# find_package: `cmake --install INSTALL_FROM --prefix WORK_DIR/prefix`, then the consumer finds
#               the package through CMAKE_PREFIX_PATH alone.
# subdirectory: the consumer calls add_subdirectory(SOURCE_DIR).
# fetchcontent: SOURCE_DIR is copied into a scratch git repository and the consumer fetches it
#               with FetchContent_Declare(GIT_REPOSITORY file://...) (no network needed); without
#               git, FETCHCONTENT_SOURCE_DIR_MRFLUID points FetchContent at SOURCE_DIR instead.
# The consumer's CMakeLists.txt checks what mrfluid brings and what it must not (targets,
# options, compile flags); its program checks a short run against the exact solution.
cmake_minimum_required(VERSION 3.20)

foreach(required MODE SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${required} OR "${${required}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: pass -D${required}=...")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if(NOT result STREQUAL "0")
    message(FATAL_ERROR "consumer (${MODE}): ${what} failed (${result}):\n  ${ARGN}")
  endif()
endfunction()

# The consumer's build must see only its own flags, not the caller's environment.
foreach(variable CXXFLAGS CPPFLAGS LDFLAGS CMAKE_PREFIX_PATH CMAKE_BUILD_TYPE)
  unset(ENV{${variable}})
endforeach()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")

set(configure_args "-DMRFLUID_CONSUME=${MODE}" "-DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON")
if(DEFINED GENERATOR AND NOT GENERATOR STREQUAL "")
  list(APPEND configure_args -G "${GENERATOR}")
endif()
foreach(variable MAKE_PROGRAM CXX_COMPILER)
  if(DEFINED ${variable} AND NOT "${${variable}}" STREQUAL "")
    list(APPEND configure_args "-DCMAKE_${variable}=${${variable}}")
  endif()
endforeach()
if(DEFINED Eigen3_DIR AND NOT Eigen3_DIR STREQUAL "")
  list(APPEND configure_args "-DEigen3_DIR=${Eigen3_DIR}")
endif()

if(MODE STREQUAL "find_package")
  if(NOT DEFINED INSTALL_FROM)
    message(FATAL_ERROR "run_consumer.cmake: find_package needs -DINSTALL_FROM=<mrfluid build>")
  endif()
  set(prefix "${WORK_DIR}/prefix")
  run("cmake --install" "${CMAKE_COMMAND}" --install "${INSTALL_FROM}" --prefix "${prefix}")
  file(GLOB_RECURSE config RELATIVE "${prefix}" "${prefix}/*/mrfluidConfig.cmake")
  file(GLOB installed_bin "${prefix}/bin/*")
  if(NOT EXISTS "${prefix}/include/mrfluid/core/types.hpp" OR NOT config)
    message(FATAL_ERROR "consumer (find_package): the install lacks include/mrfluid/ or "
                        "mrfluidConfig.cmake")
  endif()
  if(installed_bin)
    message(FATAL_ERROR "consumer (find_package): the install holds programs: ${installed_bin}")
  endif()
  message(STATUS "installed into ${prefix}; package config ${config}")
  list(APPEND configure_args "-DCMAKE_PREFIX_PATH=${prefix}")
elseif(MODE STREQUAL "subdirectory")
  list(APPEND configure_args "-DMRFLUID_SOURCE_DIR=${SOURCE_DIR}")
elseif(MODE STREQUAL "fetchcontent")
  if(NOT DEFINED GIT_EXECUTABLE OR GIT_EXECUTABLE STREQUAL "")
    find_program(GIT_EXECUTABLE git)
  endif()
  if(GIT_EXECUTABLE)
    set(repository "${WORK_DIR}/mrfluid-repository")
    file(MAKE_DIRECTORY "${repository}")
    foreach(entry CMakeLists.txt CMakePresets.json LICENSE README.md cmake include tests examples
                  benchmarks docs)
      if(EXISTS "${SOURCE_DIR}/${entry}")
        file(COPY "${SOURCE_DIR}/${entry}" DESTINATION "${repository}")
      endif()
    endforeach()
    set(git "${GIT_EXECUTABLE}" -C "${repository}" -c user.name=mrfluid-test
            -c user.email=mrfluid-test@localhost -c commit.gpgsign=false)
    run("git init" ${git} init --quiet --initial-branch=main)
    run("git add" ${git} add --all)
    run("git commit" ${git} commit --quiet --message "snapshot for the FetchContent test")
    list(APPEND configure_args "-DMRFLUID_GIT_URL=file://${repository}")
  else()
    message(STATUS "git not found: FetchContent uses FETCHCONTENT_SOURCE_DIR_MRFLUID")
    list(APPEND configure_args "-DMRFLUID_GIT_URL=file:///nonexistent/mrfluid.git"
                               "-DFETCHCONTENT_SOURCE_DIR_MRFLUID=${SOURCE_DIR}")
  endif()
else()
  message(FATAL_ERROR "run_consumer.cmake: MODE = '${MODE}': expected find_package, "
                      "subdirectory or fetchcontent")
endif()

set(build "${WORK_DIR}/build")
run("configure" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${build}"
    ${configure_args})
run("build" "${CMAKE_COMMAND}" --build "${build}" --config Release)
foreach(candidate "${build}/mrfluid_consumer" "${build}/Release/mrfluid_consumer")
  if(EXISTS "${candidate}")
    set(program "${candidate}")
    break()
  endif()
endforeach()
if(NOT DEFINED program)
  message(FATAL_ERROR "consumer (${MODE}): no mrfluid_consumer program in ${build}")
endif()
run("run" "${program}")
message(STATUS "consumer (${MODE}): configured, built and ran")
