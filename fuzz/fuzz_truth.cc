// libFuzzer target: the truth readers (docs/formats.md), the same bytes read
// as the project's truth file (ReadTruth, 17 columns) and as an i2Nav .nav
// reference (ReadI2NavReference, 11 columns, geodetic to local NED).
// fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("truth");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError([&] { wheelins::ReadTruth(path); });
  wheelins::fuzz::ExpectOnlyInputError([&] { wheelins::ReadI2NavReference(path); });
  return 0;
}
