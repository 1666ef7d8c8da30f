// libFuzzer target: the KF-GINS / OB_GINS GNSS file (wheelins/core/gnss_io.h,
// docs/formats.md): ReadGnssFile, then what a run does with the fixes
// (CheckGnssSpan, LocalNed about the first fix) and the writer's round trip
// (WriteGnssFile, read back). fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/core/gnss_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("gnss.txt");
  static wheelins::fuzz::MemoryFile copy("gnss_copy.txt");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError([&] {
    const std::vector<wheelins::GnssFix> fixes = wheelins::ReadGnssFile(path);
    wheelins::CheckGnssSpan(fixes, fixes.front().t, fixes.back().t, path);
    const wheelins::LocalNed ned(fixes.front().position);
    for (const wheelins::GnssFix& f : fixes) (void)ned.FromNed(ned.ToNed(f.position));
    wheelins::WriteGnssFile(copy.path(), fixes);
    (void)wheelins::ReadGnssFile(copy.path());
  });
  return 0;
}
