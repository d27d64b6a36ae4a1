# Every public header compiles on its own: for each include/**/*.hpp (globbed now, when the test
# runs, so headers added since configuring are covered), a generated translation unit includes it
# (twice, to check the include guard) and nothing else, and the compiler checks it with
# -std=c++20 -Wall -Wextra -Wpedantic -Werror -fsyntax-only.
#
#   cmake -DCOMPILER=<c++ compiler> -DSOURCE_DIR=<mrfluid source> -DWORK_DIR=<scratch dir>
#         [-DINCLUDE_DIRS=<dir>|<dir>...] [-DJOBS=2] -P check_headers.cmake
#
# INCLUDE_DIRS (Eigen's) are separated by '|'. JOBS compilers run at once: each batch is one
# execute_process with several COMMANDs, which CMake starts together (as a pipeline; -fsyntax-only
# writes nothing to stdout, so nothing flows through it). A failing header is compiled again on
# its own so that its diagnostics are printed unmixed.
cmake_minimum_required(VERSION 3.20)

foreach(required COMPILER SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${required} OR "${${required}}" STREQUAL "")
    message(FATAL_ERROR "check_headers.cmake: pass -D${required}=...")
  endif()
endforeach()
if(NOT DEFINED JOBS OR JOBS LESS 1)
  set(JOBS 2)
endif()

file(GLOB_RECURSE headers RELATIVE "${SOURCE_DIR}/include"
  "${SOURCE_DIR}/include/*.hpp" "${SOURCE_DIR}/include/*.h")
list(SORT headers)
list(LENGTH headers count)
if(count EQUAL 0)
  message(FATAL_ERROR "no headers found under ${SOURCE_DIR}/include")
endif()

set(flags -std=c++20 -Wall -Wextra -Wpedantic -Werror -fsyntax-only "-I${SOURCE_DIR}/include")
if(DEFINED INCLUDE_DIRS AND NOT INCLUDE_DIRS STREQUAL "")
  string(REPLACE "|" ";" include_dirs "${INCLUDE_DIRS}")
  foreach(dir IN LISTS include_dirs)
    list(APPEND flags "-I${dir}")
  endforeach()
endif()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(units "")
foreach(header IN LISTS headers)
  string(MAKE_C_IDENTIFIER "${header}" name)
  set(unit "${WORK_DIR}/${name}.cpp")
  file(WRITE "${unit}" "#include <${header}>\n#include <${header}>  // the include guard holds\n")
  list(APPEND units "${unit}")
endforeach()

message(STATUS "${COMPILER}: ${count} headers, ${JOBS} at a time, flags: ${flags}")
set(failed "")
set(start 0)
while(start LESS count)
  set(batch_headers "")
  set(commands "")
  math(EXPR stop "${start} + ${JOBS} - 1")
  if(stop GREATER_EQUAL count)
    math(EXPR stop "${count} - 1")
  endif()
  foreach(k RANGE ${start} ${stop})
    list(GET headers ${k} header)
    list(GET units ${k} unit)
    list(APPEND batch_headers "${header}")
    list(APPEND commands COMMAND "${COMPILER}" ${flags} "${unit}")
  endforeach()
  execute_process(${commands} RESULTS_VARIABLE results OUTPUT_QUIET ERROR_QUIET)
  foreach(header result IN ZIP_LISTS batch_headers results)
    if(NOT result STREQUAL "0")
      list(APPEND failed "${header}")
    endif()
  endforeach()
  math(EXPR start "${stop} + 1")
endwhile()

if(failed)
  foreach(header IN LISTS failed)
    string(MAKE_C_IDENTIFIER "${header}" name)
    execute_process(COMMAND "${COMPILER}" ${flags} "${WORK_DIR}/${name}.cpp"
      RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE out)
    message("---- ${header} does not compile alone (exit ${result}):\n${out}")
  endforeach()
  list(LENGTH failed nfailed)
  list(JOIN failed "\n  " list)
  message(FATAL_ERROR "${nfailed} of ${count} headers are not self-contained and warning-free "
                      "with ${COMPILER}:\n  ${list}")
endif()
message(STATUS "all ${count} headers compile alone with ${COMPILER}")
