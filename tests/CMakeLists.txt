# One doctest executable per folder of include/mrfluid/ (tests/ mirrors include/). Adding a test
# is adding a .cpp file to the right folder.
find_package(doctest REQUIRED)

add_library(mrfluid_test_main STATIC doctest_main.cpp)
target_link_libraries(mrfluid_test_main PUBLIC mrfluid::mrfluid doctest::doctest PRIVATE mrfluid_warnings)
target_include_directories(mrfluid_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

foreach(area core neighbour contact integrate fluid magnetic analysis io robustness hard_cases)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(sources)
    add_executable(test_${area} ${sources})
    target_link_libraries(test_${area} PRIVATE mrfluid_test_main mrfluid_warnings)
    # One ctest case per source file (`<area>/<file stem>`, e.g. hard_cases/strong_fields), so
    # ctest -j spreads a folder's cases over the cores and each has its own 600 s limit (under the
    # sanitizers the slowest file runs some 15-25x its Release time). A file whose filter selects
    # no test case fails instead of passing with nothing run (test cases belong in the .cpp files:
    # one in a header would be filtered out).
    foreach(source ${sources})
      get_filename_component(file ${source} NAME)
      get_filename_component(stem ${source} NAME_WE)
      string(REGEX REPLACE "^test_" "" stem ${stem})
      add_test(NAME ${area}/${stem} COMMAND test_${area} --source-file=*/${area}/${file})
      set_tests_properties(${area}/${stem} PROPERTIES TIMEOUT 600 LABELS ${area}
        FAIL_REGULAR_EXPRESSION "test cases: +0 [|]")
    endforeach()
  endif()
endforeach()

# robustness (issue 8) also tests the paper programs' flag parsing (examples/paper_scene.hpp),
# which uses CLI11 as the examples do.
if(TARGET test_robustness)
  find_package(CLI11 CONFIG REQUIRED)
  target_link_libraries(test_robustness PRIVATE CLI11::CLI11)
endif()

# libFuzzer targets, only with a compiler that supports them (clang++): tests/fuzz.
add_subdirectory(fuzz)

# Project-level checks (headers alone, consumer projects): cmake/checks.cmake, if present.
include(${PROJECT_SOURCE_DIR}/cmake/checks.cmake OPTIONAL)
