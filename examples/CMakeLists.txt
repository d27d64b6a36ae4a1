# Each examples/*.cpp is one program. The paper scenes parse their flags with CLI11
# (Debian: libcli11-dev), which only the examples use.
find_package(CLI11 CONFIG REQUIRED)

# The git revision of the sources, for the run manifests: a header regenerated at every build.
set(revision_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(mrfluid_source_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${revision_dir}/mrfluid_source_revision.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/source_revision.cmake
  BYPRODUCTS ${revision_dir}/mrfluid_source_revision.hpp
  COMMENT "Recording the source revision for the examples' manifests")

file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${example_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE mrfluid::mrfluid mrfluid_warnings)
  if(name MATCHES "^paper_")
    target_link_libraries(${name} PRIVATE CLI11::CLI11)
    add_dependencies(${name} mrfluid_source_revision)
    target_include_directories(${name} PRIVATE ${revision_dir})
  endif()
endforeach()
