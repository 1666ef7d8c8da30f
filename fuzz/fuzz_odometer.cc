// libFuzzer target: the odometer reader (t, speed; docs/formats.md), the same
// bytes read as the text layout and as the binary float64-pair layout.
// fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/core/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("odo");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError(
      [&] { wheelins::ReadOdometer(path, wheelins::OdoFileFormat::kText); });
  wheelins::fuzz::ExpectOnlyInputError(
      [&] { wheelins::ReadOdometer(path, wheelins::OdoFileFormat::kBinary); });
  return 0;
}
