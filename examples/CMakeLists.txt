# Each examples/*.cpp is one program. The paper scenes parse their flags with CLI11
# (Debian: libcli11-dev), which only the examples use.
find_package(CLI11 CONFIG REQUIRED)

file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid mrfluid_warnings)
  if(name MATCHES "^paper_")
    target_link_libraries(${name} PRIVATE CLI11::CLI11)
  endif()
endforeach()
