// libFuzzer target: the Xsens DOT CSV reader of the WID importer
// (importers::ReadXsensDotCsv, docs/wid.md): columns found by name, rows
// dropped with a reason. fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/importers/xsens_dot.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("IMU.csv");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError([&] {
    const wheelins::importers::DotRecording rec = wheelins::importers::ReadXsensDotCsv(path);
    (void)wheelins::importers::Summary(rec);
  });
  return 0;
}
