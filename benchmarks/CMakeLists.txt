# One Google Benchmark executable per benchmarks/*.cpp: mrfluid_add_benchmark(name source).
find_package(benchmark REQUIRED)

function(mrfluid_add_benchmark name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid benchmark::benchmark_main mrfluid_warnings)
endfunction()

file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(source ${benchmark_sources})
  get_filename_component(name ${source} NAME_WE)
  mrfluid_add_benchmark(${name} ${source})
endforeach()
