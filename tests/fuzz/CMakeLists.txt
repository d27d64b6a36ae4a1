# libFuzzer targets (issue 8), built only when the compiler supports -fsanitize=fuzzer (clang++;
# Debian's clang-14 ships the runtime, libclang_rt.fuzzer). g++ builds skip them silently.
#
#   cmake -S . -B build/fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#         -DMRFLUID_BUILD_EXAMPLES=OFF -DMRFLUID_BUILD_BENCHMARKS=OFF
#   cmake --build build/fuzz --target fuzz_scene_file
#   build/fuzz/tests/fuzz/fuzz_scene_file -max_total_time=30 <scratch corpus> tests/fuzz/corpus
#
# The ctest case fuzz_scene_file_corpus replays the seed corpus (tests/fuzz/corpus, kept in the
# repository) without fuzzing: a regression check that takes well under a second.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
check_cxx_source_compiles([=[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]=] MRFLUID_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
if(NOT MRFLUID_HAVE_LIBFUZZER)
  return()
endif()

find_package(CLI11 CONFIG QUIET)
if(NOT CLI11_FOUND)
  message(STATUS "mrfluid: CLI11 not found; the scene-file fuzzer is not built")
  return()
endif()
set(mrfluid_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_executable(fuzz_scene_file fuzz_scene_file.cpp)
target_link_libraries(fuzz_scene_file PRIVATE mrfluid::mrfluid CLI11::CLI11 mrfluid_warnings)
target_compile_options(fuzz_scene_file PRIVATE ${mrfluid_fuzz_flags})
target_link_options(fuzz_scene_file PRIVATE ${mrfluid_fuzz_flags})
add_test(NAME fuzz_scene_file_corpus
         COMMAND fuzz_scene_file -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set_tests_properties(fuzz_scene_file_corpus PROPERTIES TIMEOUT 120 LABELS fuzz)
