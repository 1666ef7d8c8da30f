// libFuzzer target: the configuration loader as wheelins_run uses it
// (docs/config.md): ConfigReader::Load, LoadRunConfig (native or original
// Wheel-INS layout, detected), the EKF section (ekf::ReadEkfOptions) and the
// unknown-key check. The corpus holds both layouts. Relative paths resolve
// against /proc/self/fd; no file named in the config is opened.
// fuzz_input.h states the contract.
#include "fuzz_input.h"
#include "wheelins/core/config.h"
#include "wheelins/ekf/ekf_options.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static wheelins::fuzz::MemoryFile file("config.yaml");
  const std::string& path = file.Write(data, size);
  wheelins::fuzz::ExpectOnlyInputError([&] {
    const wheelins::ConfigReader root = wheelins::ConfigReader::Load(path);
    const wheelins::RunConfig run = wheelins::LoadRunConfig(root, {"ekf"});
    const wheelins::ekf::EkfOptions options = wheelins::ekf::ReadEkfOptions(root.Child("ekf"));
    root.CheckNoUnknownKeys();
    (void)run;
    (void)options;
  });
  return 0;
}
