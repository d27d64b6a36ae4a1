# Strict warnings for mrfluid's own tests, examples and benchmarks. An INTERFACE target that our
# targets link privately; it is neither installed nor exported, so no consumer inherits it.
add_library(mrfluid_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(mrfluid_warnings INTERFACE -Wall -Wextra -Wpedantic)
  option(MRFLUID_WERROR "Treat warnings as errors in mrfluid's own targets" ON)
  if(MRFLUID_WERROR)
    target_compile_options(mrfluid_warnings INTERFACE -Werror)
  endif()
endif()
