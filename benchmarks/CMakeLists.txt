# One Google Benchmark executable per benchmarks/*.cpp: mrfluid_add_benchmark(name source).
find_package(benchmark REQUIRED)

function(mrfluid_add_benchmark name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid benchmark::benchmark_main mrfluid_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples)  # paper_physics.hpp
endfunction()

file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  mrfluid_add_benchmark(${name} ${source})
endforeach()

# Speed-against-error reports: plain programs (report_*.cpp) that print a table.
file(GLOB report_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report_*.cpp)
foreach(source ${report_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid mrfluid_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
endforeach()

# Peer comparisons (benchmarks/peers/): the scene writer and our matching runs; the peers
# themselves (LAMMPS, LIGGGHTS) are run by benchmarks/peers/run_peers.sh, never by ctest.
file(GLOB peer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/peers/*.cpp)
foreach(source ${peer_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid mrfluid_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
endforeach()

# Target 4 (pay only for what a scene uses): the contact scene in two more translation units.
target_sources(report_pay_only PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pay_only/full_build.cpp
                                       ${CMAKE_CURRENT_SOURCE_DIR}/pay_only/lean_build.cpp)
