// Compiled with the consumer's own (default) flags. It triggers -Wall (unused variable), -Wextra
// (unused parameter) and -Wpedantic (zero-size array) warnings on purpose: if mrfluid::mrfluid
// leaked its warning flags and -Werror into this project, this file would not build.
namespace {
struct ZeroSizeArray {
  int count;
  int values[0];
};
}  // namespace

int mrfluid_consumer_sloppy_code(int unused_parameter) {
  int unused_variable = 0;
  return static_cast<int>(sizeof(ZeroSizeArray));
}
