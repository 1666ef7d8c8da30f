// libFuzzer target: the WID GNSS.csv reader (importers::ReadWidGnssCsv,
// docs/wid.md) and its conversion to local NED truth (ToLocalNed).
// fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/importers/wid_gnss.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("GNSS.csv");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError([&] {
    const wheelins::importers::WidGnss gnss = wheelins::importers::ReadWidGnssCsv(path);
    (void)wheelins::importers::ToLocalNed(gnss);
    (void)wheelins::importers::Summary(gnss);
  });
  return 0;
}
